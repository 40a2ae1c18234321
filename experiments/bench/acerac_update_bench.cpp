// acerac_update_bench: milliseconds per ACERAC gradient step at the paper's settings with Ant's
// dimensions (obs 28, act 8, minibatch 256, τ 4, 256-256 tanh), next to this machine's GEMM
// throughput on the same layer shapes measured in the same run, so the update's share of the GEMM
// roofline is printed (perf-notes.md); then end-to-end training steps/s on the real Ant env
// (act, env step, store, one update per step). Wall and CPU times are both printed: the machine is
// shared, so wall time alone mixes in other people's load.
// Usage: acerac_update_bench [iterations=200] [ant_steps=400]
#include <malloc.h>
#include <time.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "acerac/algorithm/acerac_agent.h"
#include "acerac/core/compute_threads.h"
#include "acerac/core/vec_env.h"
#include "experiments/registrations.h"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double cpu_ms(clockid_t clock) {
    timespec ts{};
    clock_gettime(clock, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
double process_cpu_ms() { return cpu_ms(CLOCK_PROCESS_CPUTIME_ID); }  // all threads (OpenBLAS)
double thread_cpu_ms() { return cpu_ms(CLOCK_THREAD_CPUTIME_ID); }    // the calling thread

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Gemm {
    int64_t m, k, n;
    double flops() const { return 2.0 * m * k * n; }
};

// Every matrix product of one update. Actor: forward on B·τ window rows (with gradient) and B
// predecessor rows (without); critic: forward on B start rows (with gradient) and B·τ next
// observations (without). Backward: weight gradients of every layer, input gradients of all but
// the first layer (observations need none).
std::vector<Gemm> update_gemms(int64_t obs, int64_t act, int64_t batch, int64_t tau,
                               const std::vector<int64_t>& hidden) {
    std::vector<Gemm> g;
    auto net = [&](int64_t out, int64_t rows_grad, int64_t rows_nograd) {
        std::vector<int64_t> sizes = {obs};
        sizes.insert(sizes.end(), hidden.begin(), hidden.end());
        sizes.push_back(out);
        for (size_t l = 0; l + 1 < sizes.size(); ++l) {
            const int64_t in = sizes[l], o = sizes[l + 1];
            g.push_back({rows_grad + rows_nograd, in, o});  // forward
            g.push_back({o, rows_grad, in});                // dW = gᵀ x
            if (l > 0) g.push_back({rows_grad, o, in});     // dx = g W
        }
    };
    net(act, batch * tau, batch);
    net(1, batch, batch * tau);
    return g;
}

struct Timing {
    double wall_ms, cpu_ms;  // medians
};

Timing time_gemm(const Gemm& s, int reps) {
    auto a = torch::randn({s.m, s.k}), b = torch::randn({s.k, s.n});
    auto c = torch::empty({s.m, s.n});
    for (int i = 0; i < 5; ++i) torch::mm_out(c, a, b);
    std::vector<double> t, cpu;
    for (int i = 0; i < reps; ++i) {
        auto t0 = Clock::now();
        const double c0 = process_cpu_ms();
        torch::mm_out(c, a, b);
        cpu.push_back(process_cpu_ms() - c0);
        t.push_back(ms_since(t0));
    }
    return {median(t), median(cpu)};
}

// One thread layout: update threads inside the agent and OpenBLAS threads per BLAS call.
struct Layout {
    int update_threads, blas_threads;
    std::string name() const {
        return std::to_string(update_threads) + " update thread" + (update_threads > 1 ? "s" : "") +
               ", OpenBLAS " + std::to_string(blas_threads);
    }
};

// End-to-end training on the real Ant env: act, step, store and (after learning starts) one
// update per env step, as the Trainer's loop. Prints env steps/s over the timed steps (wall and
// process CPU).
void ant_end_to_end(int64_t timed_steps, const Layout& layout) {
    auto env = acerac::make_vec_env("Ant", acerac::EnvOptions{}, 1, 1);
    acerac::AceracOptions options;  // paper defaults, learning starts after 1000 steps
    options.memory(100000);
    acerac::AceracAgent agent({env->spec(), 1, 0, layout.update_threads}, options);
    env->reset(0);
    auto step = [&] {
        auto action = agent.act(env->obs(), env->episode_start(), acerac::ActMode::kExplore);
        agent.observe(env->step(action));
        if (agent.ready_to_update()) agent.update();
    };
    while (!agent.ready_to_update()) step();
    for (int i = 0; i < 20; ++i) step();  // warm-up
    const auto t0 = Clock::now();
    const double c0 = process_cpu_ms();
    for (int64_t i = 0; i < timed_steps; ++i) step();
    const double wall = ms_since(t0), cpu = process_cpu_ms() - c0;
    std::printf(
        "  Ant end to end (1 env, 1 update/step, %lld steps): %.1f steps/s wall "
        "(%.2f ms wall, %.2f ms CPU per step)\n",
        static_cast<long long>(timed_steps), timed_steps * 1e3 / wall, wall / timed_steps,
        cpu / timed_steps);
}

// Median wall and CPU ms of one update with the agent's replay filled with random data.
Timing time_update(const Layout& layout, int iterations) {
    const int64_t obs = 28, act = 8;
    acerac::AceracOptions options;  // paper defaults: B 256, τ 4, 256-256 tanh
    options.memory(20000);
    acerac::EnvSpec spec;
    spec.name = "AntDims";
    spec.obs_dim = static_cast<int>(obs);
    spec.act_dim = static_cast<int>(act);
    spec.action_low.assign(act, -1.0);
    spec.action_high.assign(act, 1.0);
    spec.max_episode_steps = 1000;
    torch::manual_seed(0);
    acerac::AceracAgent agent({spec, 1, 0, layout.update_threads}, options);

    // Fill the replay with 10k random transitions, episodes of 1000 steps (some terminated early).
    acerac::StepBatch b;
    for (int t = 0; t < 10000; ++t) {
        b.obs = torch::randn({1, obs});
        b.episode_start = torch::full({1}, t % 1000 == 0, torch::kBool);
        b.action = agent.act(b.obs, b.episode_start, acerac::ActMode::kExplore);
        b.reward = torch::randn({1});
        b.next_obs = torch::randn({1, obs});
        b.terminated = torch::full({1}, t % 997 == 996, torch::kBool);
        b.truncated = torch::full({1}, t % 1000 == 999, torch::kBool);
        agent.observe(b);
    }
    std::vector<double> times, cpu_times;
    for (int i = 0; i < 20; ++i) agent.update();
    for (int i = 0; i < iterations; ++i) {
        auto t0 = Clock::now();
        const double c0 = process_cpu_ms();
        agent.update();
        cpu_times.push_back(process_cpu_ms() - c0);
        times.push_back(ms_since(t0));
    }
    return {median(times), median(cpu_times)};
}

}  // namespace

int main(int argc, char** argv) {
    // As the acerac binary: keep large blocks in the heap (glibc would mmap/munmap every tensor
    // >= 128 KiB; page faults dominated the update in these VMs, perf-notes).
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    at::set_num_threads(1);  // one LibTorch thread, as configure_compute_threads()
    const int iterations = argc > 1 ? std::atoi(argv[1]) : 200;
    const int64_t ant_steps = argc > 2 ? std::atoll(argv[2]) : 400;
    acerac::register_builtin();

    const int64_t obs = 28, act = 8;
    const acerac::AceracOptions options;
    const int default_blas = acerac::blas_threads();
    if (default_blas < 0) std::printf("warning: LibTorch is not running on OpenBLAS\n");
    std::printf(
        "ACERAC update, Ant dims (obs %lld, act %lld), batch %lld, tau %lld, hidden 256-256, "
        "LibTorch threads %d, OpenBLAS default threads %d\n",
        static_cast<long long>(obs), static_cast<long long>(act),
        static_cast<long long>(options.batch_size()), static_cast<long long>(options.tau()),
        at::get_num_threads(), default_blas);

    // The roofline: the update's GEMMs timed alone, on one OpenBLAS thread and on the default
    // count. One thread is the reference: on 2 cores that is one core's GEMM throughput.
    double flops = 0;
    for (const Gemm& g :
         update_gemms(obs, act, options.batch_size(), options.tau(), options.hidden())) {
        flops += g.flops();
    }
    auto roofline = [&](int threads) {
        acerac::set_blas_threads(threads);
        double ms = 0;
        for (const Gemm& g :
             update_gemms(obs, act, options.batch_size(), options.tau(), options.hidden())) {
            ms += time_gemm(g, 30).wall_ms;
        }
        return ms;
    };
    const double roof1 = roofline(1);
    const double roof_default = default_blas > 1 ? roofline(default_blas) : roof1;
    std::printf("update FLOPs (GEMMs): %.3f GFLOP\n", flops * 1e-9);
    std::printf(
        "GEMM roofline on the same shapes: %.2f ms on 1 OpenBLAS thread (%.1f GFLOP/s), "
        "%.2f ms on %d (%.1f GFLOP/s)\n",
        roof1, flops * 1e-6 / roof1, roof_default, std::max(default_blas, 1),
        flops * 1e-6 / roof_default);

    std::vector<Layout> layouts = {{1, std::max(default_blas, 1)}, {1, 1}, {2, 1}};
    if (default_blas <= 1) layouts.erase(layouts.begin());
    for (const Layout& layout : layouts) {
        acerac::set_blas_threads(layout.blas_threads);
        const Timing t = time_update(layout, iterations);
        // Two cores' roofline is half the one-thread time: what two perfectly balanced streams of
        // GEMMs could reach.
        const double roof = layout.update_threads > 1 ? roof1 / 2 : std::min(roof1, roof_default);
        std::printf(
            "%s: update %.2f ms wall, %.2f ms CPU (median of %d; %.1f GFLOP/s) = %.1f %% of "
            "the 1-thread roofline, %.1f %% of the %s roofline\n",
            layout.name().c_str(), t.wall_ms, t.cpu_ms, iterations, flops * 1e-6 / t.wall_ms,
            100.0 * roof1 / t.wall_ms, 100.0 * roof / t.wall_ms,
            layout.update_threads > 1 ? "2-core" : "best single-stream");
        std::fflush(stdout);
        if (ant_steps > 0) ant_end_to_end(ant_steps, layout);
        std::fflush(stdout);
    }
    return 0;
}
