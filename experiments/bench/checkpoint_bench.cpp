// Saving and loading the envs' state in a checkpoint, against the number of envs: the time per env
// must stay flat (linear in all), as each doubling shows next to the smallest count's.
// usage: checkpoint_bench [env=Pendulum] [max_envs=65536]
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/base/memory_budget.h"
#include "acerac/core/env/vec_env.h"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
    torch::set_num_threads(1);
    const std::string env = argc > 1 ? argv[1] : "Pendulum";
    const int max_envs = argc > 2 ? std::stoi(argv[2]) : 65536;
    std::printf("%-8s %10s %10s %10s %12s %12s %10s\n", "envs", "save s", "load s", "MiB",
                "save us/env", "load us/env", "vs first");
    double first_per_env = 0, env_bytes = 0;
    for (int n = 1024; n <= max_envs; n *= 2) {
        // A Bullet env takes megabytes (Hopper ~7 MiB): stop before the envs outgrow
        // the memory instead of being killed.
        const double need = 1.1 * n * env_bytes;
        if (need > 0.8 * acerac::available_memory_bytes()) {
            std::printf("(stopped before %d envs: about %s needed)\n", n,
                        acerac::format_bytes(need).c_str());
            break;
        }
        const double heap_before = acerac::heap_in_use_bytes();
        auto vec = acerac::make_vec_env(env, {}, n, 1);
        env_bytes = std::max(env_bytes, (acerac::heap_in_use_bytes() - heap_before) / n);
        vec->reset(0);
        auto t0 = std::chrono::steady_clock::now();
        acerac::TensorArchive archive;
        vec->save(archive);
        const std::string bytes = archive.to_bytes();
        const double save_s = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        vec->load(acerac::TensorArchive::from_bytes(bytes, "bench"));
        const double load_s = seconds_since(t0);
        const double per_env = (save_s + load_s) / n * 1e6;
        if (first_per_env == 0) first_per_env = per_env;
        std::printf("%-8d %10.3f %10.3f %10.1f %12.2f %12.2f %9.2fx\n", n, save_s, load_s,
                    static_cast<double>(bytes.size()) / (1 << 20), save_s / n * 1e6,
                    load_s / n * 1e6, per_env / first_per_env);
    }
    return 0;
}
