// update_bench: the cost of one update of every agent at its paper settings with Ant's dimensions
// (obs 28, act 8), next to figures measured in the same run on this machine:
//   - the GEMM roofline: every matrix product of the update timed alone on one OpenBLAS thread
//     (the update's FLOPs over that time is one core's GEMM throughput on these shapes);
//   - the fwd+bwd unit: one forward and backward pass of the agent's trained networks on one
//     minibatch (SAC: actor and both critics), so "update = N units" says how much work beyond
//     the unavoidable passes the update does;
//   - end-to-end env steps/s on the real Ant env (act, step, store, update on the agent's cadence).
// ACERAC and ACER are measured with 1 and 2 update threads (actor and critic halves in parallel),
// SAC in its default critics-first order and, as "sac-sim", in the simultaneous order (RLlib's)
// that its two update threads need.
// Usage: update_bench [iterations=100] [ant_steps=300] [agents...]
#include <malloc.h>
#include <time.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/agent/mlp.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/vec_env.h"
#include "acerac/core/run/compute_threads.h"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
double process_cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}
double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

constexpr int64_t kObs = 28, kAct = 8, kHidden = 256;

// ---- GEMMs of each update ----

struct Gemm {
    int64_t m, k, n;
    double count = 1;  // how many times per update (may be fractional: an expectation)
    double flops() const { return 2.0 * m * k * n * count; }
};

// The products of an MLP in -> 256 -> 256 -> out: forward on `rows_forward` rows; backward on
// `rows_backward` rows with weight gradients (dW = gᵀx) when `weights` and input gradients
// (dx = gW) of every layer but the first, or of the first too when `input_grad`.
void mlp_gemms(std::vector<Gemm>& g, int64_t in, int64_t out, int64_t rows_forward,
               int64_t rows_backward, bool weights, bool input_grad, double count = 1) {
    const std::vector<int64_t> sizes = {in, kHidden, kHidden, out};
    for (size_t l = 0; l + 1 < sizes.size(); ++l) {
        const int64_t a = sizes[l], b = sizes[l + 1];
        if (rows_forward > 0) g.push_back({rows_forward, a, b, count});
        if (rows_backward == 0) continue;
        if (weights) g.push_back({b, rows_backward, a, count});
        if (l > 0 || input_grad) g.push_back({rows_backward, b, a, count});
    }
}

// The networks an agent trains, as (in, out), and its minibatch rows: the fwd+bwd unit.
struct Unit {
    std::vector<std::pair<int64_t, int64_t>> nets;
    int64_t rows;
    std::string activation;
};

struct AgentPlan {
    Unit unit;
    // GEMMs of one update; PPO's depend on how many minibatches ran (its KL stop).
    std::vector<Gemm> (*gemms)(double minibatches);
};

std::vector<Gemm> acerac_gemms(double) {
    const int64_t B = 256, tau = 4;
    std::vector<Gemm> g;
    mlp_gemms(g, kObs, kAct, B * tau + B, B * tau, true, false);  // actor: window + predecessor
    mlp_gemms(g, kObs, 1, B + B * tau, B, true, false);           // critic: V(s_i), V(s_{i+n})
    return g;
}

std::vector<Gemm> sac_gemms(double) {
    const int64_t B = 256;
    std::vector<Gemm> g;
    mlp_gemms(g, kObs, 2 * kAct, 2 * B, B, true, false);  // actor: next obs (target), obs (loss)
    mlp_gemms(g, kObs + kAct, 1, B, 0, false, false, 2);  // target critics
    mlp_gemms(g, kObs + kAct, 1, B, B, true, false, 2);   // critic regression
    mlp_gemms(g, kObs + kAct, 1, B, B, false, true, 2);   // actor loss through frozen critics
    return g;
}

std::vector<Gemm> ppo_gemms(double minibatches) {
    const int64_t T = 2048, mb = 64;
    std::vector<Gemm> g;
    mlp_gemms(g, kObs, kAct, T, 0, false, false);   // old log-probabilities
    mlp_gemms(g, kObs, 1, 2 * T, 0, false, false);  // V(s_t), V(s'_t)
    mlp_gemms(g, kObs, kAct, mb, mb, true, false, minibatches);
    mlp_gemms(g, kObs, 1, mb, mb, true, false, minibatches);
    return g;
}

std::vector<Gemm> acer_gemms(double) {
    // Trajectory length m = Geometric(0.1) + 1, 11 on average: forward passes over B·m rows.
    const int64_t B = 256, m = 11;
    std::vector<Gemm> g;
    mlp_gemms(g, kObs, kAct, B * m, 0, false, false);   // weights
    mlp_gemms(g, kObs, 1, B * m + B, 0, false, false);  // V along the trajectories, last V(s')
    mlp_gemms(g, kObs, kAct, B, B, true, false);        // actor loss on the first steps
    mlp_gemms(g, kObs, 1, B, B, true, false);           // critic loss on the first steps
    return g;
}

double time_gemms(const std::vector<Gemm>& gemms) {
    double total = 0;
    for (const Gemm& s : gemms) {
        auto a = torch::randn({s.m, s.k}), b = torch::randn({s.k, s.n});
        auto c = torch::empty({s.m, s.n});
        for (int i = 0; i < 5; ++i) torch::mm_out(c, a, b);
        std::vector<double> t;
        for (int i = 0; i < 30; ++i) {
            auto t0 = Clock::now();
            torch::mm_out(c, a, b);
            t.push_back(ms_since(t0));
        }
        total += median(t) * s.count;
    }
    return total;
}

double flops_of(const std::vector<Gemm>& gemms) {
    double f = 0;
    for (const Gemm& s : gemms) f += s.flops();
    return f;
}

// One forward and backward pass of the agent's trained networks on one minibatch, ms.
double time_unit(const Unit& unit) {
    std::vector<acerac::Mlp> nets;
    for (auto [in, out] : unit.nets) {
        acerac::MlpOptions o;
        o.in = in;
        o.out = out;
        o.hidden = {kHidden, kHidden};
        o.activation = acerac::parse_activation(unit.activation);
        nets.emplace_back(o);
    }
    std::vector<torch::Tensor> inputs;
    for (auto [in, out] : unit.nets) inputs.push_back(torch::randn({unit.rows, in}));
    std::vector<double> t;
    for (int rep = 0; rep < 40; ++rep) {
        auto t0 = Clock::now();
        torch::Tensor loss = torch::zeros({});
        for (size_t i = 0; i < nets.size(); ++i) {
            nets[i]->zero_grad();
            loss = loss + nets[i]->forward(inputs[i]).square().mean();
        }
        loss.backward();
        if (rep >= 5) t.push_back(ms_since(t0));
    }
    return median(t);
}

// ---- Timing the agents ----

acerac::EnvSpec ant_dims() {
    acerac::EnvSpec spec;
    spec.name = "AntDims";
    spec.obs_dim = static_cast<int>(kObs);
    spec.act_dim = static_cast<int>(kAct);
    spec.action_low.assign(kAct, -1.0);
    spec.action_high.assign(kAct, 1.0);
    spec.max_episode_steps = 1000;
    return spec;
}

// Sets one string option of a factory by its field name (the bench's variants of an agent).
class StringOption : public acerac::OptionVisitor {
  public:
    StringOption(std::string name, std::string value)
        : name_(std::move(name)), value_(std::move(value)) {}
    void field(const acerac::FieldInfo&, double&) override {}
    void field(const acerac::FieldInfo&, int64_t&) override {}
    void field(const acerac::FieldInfo&, bool&) override {}
    void field(const acerac::FieldInfo& info, std::string& v) override {
        if (info.name == name_) v = value_;
    }
    void field(const acerac::FieldInfo&, std::vector<int64_t>&) override {}

  private:
    std::string name_, value_;
};

// `label` is an agent name, or "sac-sim": SAC with --update-order simultaneous.
std::unique_ptr<acerac::Agent> make_agent(const std::string& label, const acerac::EnvSpec& spec,
                                          int update_threads) {
    torch::manual_seed(0);
    const bool sac_sim = label == "sac-sim";
    auto factory = acerac::agent_registry().get(sac_sim ? "sac" : label).make_factory();
    if (sac_sim) {
        StringOption order("update_order", "simultaneous");
        factory->visit(order);
    }
    return factory->make({spec, 1, 0, update_threads});
}

struct UpdateTiming {
    double wall_ms = 0, cpu_ms = 0;  // medians per update() call
    double env_steps_per_update = 0;
    double minibatches = 0;  // PPO's metric "minibatches" (mean), else 0
};

// Random transitions (1000-step episodes, a few terminated early) until the agent has done
// `iterations` timed updates; the first updates are warm-up.
UpdateTiming time_updates(const std::string& algo, int update_threads, int iterations) {
    auto agent = make_agent(algo, ant_dims(), update_threads);
    acerac::StepBatch b;
    std::vector<double> wall, cpu, between;
    double minibatches = 0;
    int64_t since_update = 0, updates = 0;
    const int warmup = algo == "ppo" ? 1 : 10;
    for (int64_t t = 0; updates < warmup + iterations; ++t) {
        b.obs = torch::randn({1, kObs});
        b.episode_start = torch::full({1}, t % 1000 == 0, torch::kBool);
        b.action = agent->act(b.obs, b.episode_start, acerac::ActMode::kExplore);
        b.reward = torch::randn({1});
        b.next_obs = torch::randn({1, kObs});
        b.terminated = torch::full({1}, t % 997 == 996, torch::kBool);
        b.truncated = torch::full({1}, t % 1000 == 999, torch::kBool);
        agent->observe(b);
        ++since_update;
        if (!agent->ready_to_update()) continue;
        const auto t0 = Clock::now();
        const double c0 = process_cpu_ms();
        acerac::Metrics m = agent->update();
        if (++updates > warmup) {
            wall.push_back(ms_since(t0));
            cpu.push_back(process_cpu_ms() - c0);
            between.push_back(static_cast<double>(since_update));
            for (const auto& [name, value] : m.values) {
                if (name == "minibatches") minibatches += value;
            }
        }
        since_update = 0;
    }
    return {median(wall), median(cpu), median(between), minibatches / iterations};
}

// End to end on the real Ant env, as the Trainer's loop; env steps/s over `timed_steps` steps
// after learning starts (PPO: whole rollouts, so its updates are included).
double ant_steps_per_second(const std::string& algo, int update_threads, int64_t timed_steps) {
    auto env = acerac::make_vec_env("Ant", acerac::EnvOptions{}, 1, 1);
    auto agent = make_agent(algo, env->spec(), update_threads);
    env->reset(0);
    int64_t updates = 0;
    auto step = [&] {
        auto action = agent->act(env->obs(), env->episode_start(), acerac::ActMode::kExplore);
        agent->observe(env->step(action));
        if (agent->ready_to_update()) {
            agent->update();
            ++updates;
        }
    };
    while (updates < 1) step();  // learning has started (PPO: one rollout done)
    for (int i = 0; i < 20; ++i) step();
    const auto t0 = Clock::now();
    for (int64_t i = 0; i < timed_steps; ++i) step();
    return timed_steps * 1e3 / ms_since(t0);
}

}  // namespace

int main(int argc, char** argv) {
    // As the acerac binary: keep large blocks in the heap (glibc would mmap/munmap every tensor
    // >= 128 KiB; page faults dominated the update in these VMs,
    // docs/performance.md#allocator-thresholds).
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);
    long long iterations = 100, ant_steps = 300;
    try {
        if (argc > 1) iterations = acerac::parse_int(argv[1], "iterations");
        if (argc > 2) ant_steps = acerac::parse_int(argv[2], "ant_steps");
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        iterations = 0;  // the usage line below
    }
    std::vector<std::string> algos;
    for (int i = 3; i < argc; ++i) algos.push_back(argv[i]);
    if (algos.empty()) algos = {"acerac", "sac", "sac-sim", "ppo", "acer"};
    if (iterations < 1 || iterations > 1000000 || ant_steps < 0) {
        std::fprintf(stderr,
                     "usage: update_bench [iterations in 1..1000000] [ant_steps >= 0] [agents]\n");
        return 2;
    }
    const int default_blas = acerac::blas_threads();
    if (default_blas < 0) std::printf("warning: LibTorch is not running on OpenBLAS\n");

    const std::map<std::string, AgentPlan> plans = {
        {"acerac", {{{{kObs, kAct}, {kObs, 1}}, 256, "tanh"}, acerac_gemms}},
        {"sac", {{{{kObs, 2 * kAct}, {kObs + kAct, 1}, {kObs + kAct, 1}}, 256, "relu"}, sac_gemms}},
        {"sac-sim",
         {{{{kObs, 2 * kAct}, {kObs + kAct, 1}, {kObs + kAct, 1}}, 256, "relu"}, sac_gemms}},
        {"ppo", {{{{kObs, kAct}, {kObs, 1}}, 64, "tanh"}, ppo_gemms}},
        {"acer", {{{{kObs, kAct}, {kObs, 1}}, 256, "tanh"}, acer_gemms}},
    };
    std::printf(
        "update_bench: paper settings, Ant dims (obs %lld, act %lld), 256-256 MLPs; LibTorch 1 "
        "thread; roofline and units on 1 OpenBLAS thread (default %d)\n",
        static_cast<long long>(kObs), static_cast<long long>(kAct), default_blas);
    std::printf("%-7s %4s %10s %9s %8s %8s %9s %8s %8s %7s %9s\n", "agent", "thr", "ms/update",
                "steps/upd", "GFLOP", "roof ms", "% roof", "unit ms", "units", "GFLOP/s",
                "Ant st/s");
    for (const std::string& algo : algos) {
        auto plan = plans.find(algo);
        if (plan == plans.end()) {
            std::fprintf(stderr, "update_bench: unknown agent '%s'\n", algo.c_str());
            return 2;
        }
        const bool two_halves = algo == "acerac" || algo == "acer" || algo == "sac-sim";
        for (int threads : two_halves ? std::vector<int>{1, 2} : std::vector<int>{1}) {
            at::set_num_threads(1);
            acerac::set_blas_threads(1);  // one BLAS thread per stream of work
            const UpdateTiming t = time_updates(algo, threads, algo == "ppo" ? 3 : iterations);
            const std::vector<Gemm> gemms = plan->second.gemms(t.minibatches);
            const double flops = flops_of(gemms), roof = time_gemms(gemms);
            const double unit = time_unit(plan->second.unit);
            // With 2 update threads, the roofline is that of two cores.
            const double roof_threads = roof / threads;
            // PPO updates once per 2048 steps: time whole rollouts.
            const int64_t steps = algo == "ppo" ? std::max<int64_t>(ant_steps, 4096) : ant_steps;
            const double ant = ant_steps > 0 ? ant_steps_per_second(algo, threads, steps) : 0;
            std::printf("%-7s %4d %10.2f %9.0f %8.3f %8.2f %8.1f%% %8.2f %8.2f %7.1f %9.1f\n",
                        algo.c_str(), threads, t.wall_ms, t.env_steps_per_update, flops * 1e-9,
                        roof_threads, 100.0 * roof_threads / t.wall_ms, unit, t.wall_ms / unit,
                        flops * 1e-6 / t.wall_ms, ant);
            std::fflush(stdout);
        }
    }
    std::printf(
        "ms/update: median wall time of one update() (PPO: a whole 2048-step rollout, its "
        "minibatches as run); roof ms: the same GEMMs alone (/2 with 2 threads); units: "
        "ms/update over one fwd+bwd of the trained networks on one minibatch\n");
    return 0;
}
