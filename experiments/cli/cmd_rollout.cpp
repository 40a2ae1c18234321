// acerac rollout: fixed policies (random, zero, constant) on any env, one CSV row per episode.
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>

#include "acerac/core/env_registry.h"
#include "acerac/core/run_files.h"
#include "acerac/core/strings.h"
#include "acerac/core/vec_env.h"
#include "experiments/cli/commands.h"

namespace acerac::cli {

namespace {

struct RolloutArgs {
    std::string env;
    std::string policy = "random";
    int64_t episodes = 1;
    int64_t seed = 0;
    int64_t time_scale = 1;
    std::string out;
};

// "random", "zero" or "const:V" (V in the normalised action units [-1, 1]).
struct FixedPolicy {
    enum Kind { kRandom, kConstant } kind = kRandom;
    double value = 0.0;
};

FixedPolicy parse_policy(const std::string& text) {
    if (text == "random") return {FixedPolicy::kRandom, 0.0};
    if (text == "zero") return {FixedPolicy::kConstant, 0.0};
    if (text.rfind("const:", 0) == 0) {
        double v = parse_double(text.substr(6), "--policy const:V");
        if (!std::isfinite(v))
            throw std::invalid_argument("--policy: '" + text + "' is not finite");
        return {FixedPolicy::kConstant, v};
    }
    throw std::invalid_argument("--policy: unknown policy '" + text +
                                "' (choices: random, zero, const:V)");
}

void run_rollout(const RolloutArgs& args) {
    if (args.episodes < 1) {
        throw std::invalid_argument("--episodes must be >= 1 (got " +
                                    std::to_string(args.episodes) + ")");
    }
    if (args.seed < 0) throw std::invalid_argument("--seed must be >= 0");
    const FixedPolicy policy = parse_policy(args.policy);
    EnvOptions options;
    options.time_scale = static_cast<int>(args.time_scale);
    if (args.time_scale < 1) {
        throw std::invalid_argument("--time-scale must be >= 1 (got " +
                                    std::to_string(args.time_scale) + ")");
    }
    auto env = make_vec_env(args.env, options, 1, 1);
    const int d = env->spec().act_dim;
    std::mt19937_64 rng(static_cast<uint64_t>(args.seed));
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    torch::Tensor actions = torch::zeros({1, d});

    std::string csv = "episode,seed,return,length\n";
    double sum = 0, sum2 = 0, len_sum = 0;
    for (int64_t ep = 0; ep < args.episodes; ++ep) {
        const uint64_t seed = static_cast<uint64_t>(args.seed + ep);
        env->reset(seed);
        for (;;) {
            float* a = actions.data_ptr<float>();
            for (int j = 0; j < d; ++j)
                a[j] = policy.kind == FixedPolicy::kRandom ? uniform(rng)
                                                           : static_cast<float>(policy.value);
            const StepBatch& b = env->step(actions);
            if (b.terminated.item<bool>() || b.truncated.item<bool>()) {
                const double ret = b.episode_return.item<double>();
                const long len = b.episode_length.item<int64_t>();
                csv += std::to_string(ep) + "," + std::to_string(seed) + "," + format_double(ret) +
                       "," + std::to_string(len) + "\n";
                sum += ret, sum2 += ret * ret, len_sum += len;
                break;
            }
        }
    }
    if (args.out.empty())
        std::fputs(csv.c_str(), stdout);
    else
        write_file_atomic(args.out, csv);
    const double n = static_cast<double>(args.episodes);
    const double mean = sum / n;
    std::fprintf(stderr, "%s %s: %lld episodes, return %.3f ± %.3f, length %.1f\n",
                 env->spec().name.c_str(), args.policy.c_str(),
                 static_cast<long long>(args.episodes), mean,
                 std::sqrt(std::max(0.0, sum2 / n - mean * mean)), len_sum / n);
}

}  // namespace

void add_rollout_command(CLI::App& app) {
    auto args = std::make_shared<RolloutArgs>();
    auto* cmd = app.add_subcommand(
        "rollout", "run episodes of a fixed policy; writes episode,seed,return,length per episode");
    cmd->add_option("--env", args->env, "environment name (see `acerac envs`)")->required();
    cmd->add_option("--policy", args->policy,
                    "random (uniform in [-1,1]), zero, or const:V (V in normalised units)")
        ->capture_default_str();
    cmd->add_option("--episodes", args->episodes, "number of episodes")->capture_default_str();
    cmd->add_option("--seed", args->seed, "episode k is seeded with seed + k")
        ->capture_default_str();
    cmd->add_option("--time-scale", args->time_scale, "time-step refinement K >= 1")
        ->capture_default_str();
    cmd->add_option("--out", args->out, "CSV file to write (default: stdout)");
    cmd->callback([args] { run_rollout(*args); });
}

}  // namespace acerac::cli
