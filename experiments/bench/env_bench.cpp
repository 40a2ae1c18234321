// Env steps/s: each registered env alone (Env::step) and in the VecEnv with 1 and 2 threads.
// usage: env_bench [steps_per_env=5000] [num_envs=2] [env names...]
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/vec_env.h"

namespace {

double seconds(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Random actions in [-1, 1], resets at episode ends (reset time included, as in training).
double single_env_rate(const std::string& name, int steps) {
    auto env = acerac::env_registry().make(name);
    const auto& s = env->spec();
    std::vector<float> obs(s.obs_dim);
    std::vector<double> a(s.act_dim);
    std::mt19937_64 rng(123);
    std::uniform_real_distribution<double> u(-1, 1);
    env->reset(0, obs.data());
    auto t0 = std::chrono::steady_clock::now();
    for (int t = 0; t < steps; ++t) {
        for (auto& x : a) x = u(rng) * s.action_high[0];
        auto out = env->step(a.data(), obs.data());
        if (out.terminated || out.truncated) env->reset(std::nullopt, obs.data());
    }
    return steps / seconds(t0);
}

double vec_env_rate(const std::string& name, int num_envs, int threads, int steps_per_env,
                    bool* on_threads = nullptr) {
    auto env = acerac::make_vec_env(name, {}, num_envs, threads);
    env->reset(0);
    torch::manual_seed(0);
    auto actions = torch::rand({100, num_envs, env->spec().act_dim}) * 2 - 1;
    auto t0 = std::chrono::steady_clock::now();
    for (int t = 0; t < steps_per_env; ++t) env->step(actions[t % 100]);
    if (on_threads) *on_threads = env->last_step_on_threads();
    return static_cast<double>(steps_per_env) * num_envs / seconds(t0);
}

void run(int steps, int num_envs, std::vector<std::string> names) {
    if (names.empty()) names = acerac::env_registry().names();
    for (auto& name : names) name = acerac::env_registry().get(name).name;  // before any timing
    std::printf("%-12s %14s %18s %18s %8s\n", "env", "single env/s",
                ("VecEnv x" + std::to_string(num_envs) + " 1 thr/s").c_str(),
                ("VecEnv x" + std::to_string(num_envs) + " 2 thr/s").c_str(), "speedup");
    // (the last column: how the 2-thread VecEnv stepped at the end)
    for (const auto& name : names) {
        const double single = single_env_rate(name, steps);
        const double one = vec_env_rate(name, num_envs, 1, steps / num_envs);
        bool on_threads = false;
        const double two = vec_env_rate(name, num_envs, 2, steps / num_envs, &on_threads);
        // The VecEnv steps cheap envs serially even with 2 threads (a hand-off costs more).
        std::printf("%-12s %14.0f %18.0f %18.0f %7.2fx  %s\n", name.c_str(), single, one, two,
                    two / one, on_threads ? "threads" : "serial");
    }
}

}  // namespace

int main(int argc, char** argv) {
    torch::set_num_threads(1);
    constexpr const char* kUsage = "usage: env_bench [steps_per_env >= 1] [num_envs >= 1] [envs]";
    try {
        const long long steps = argc > 1 ? acerac::parse_int(argv[1], "steps_per_env") : 5000;
        const long long num_envs = argc > 2 ? acerac::parse_int(argv[2], "num_envs") : 2;
        if (steps < 1 || num_envs < 1 || steps > (1 << 30) || num_envs > 4096) {
            std::fprintf(stderr, "%s\n", kUsage);
            return 2;
        }
        run(static_cast<int>(steps), static_cast<int>(num_envs),
            std::vector<std::string>(argv + std::min(argc, 3), argv + argc));
    } catch (const std::invalid_argument& e) {  // not an integer, or an unknown env
        std::fprintf(stderr, "error: %s\n%s\n", e.what(), kUsage);
        return 2;
    }
    return 0;
}
