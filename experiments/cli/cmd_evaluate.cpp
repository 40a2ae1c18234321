// acerac evaluate: deterministic episodes of a run's last checkpoint, optionally filmed.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "acerac/core/agent/agent.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/evaluation.h"
#include "acerac/core/run/trainer.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"
#include "experiments/cli/recording.h"
#include "experiments/cli/run_loading.h"

namespace acerac::cli {

namespace {

struct EvaluateArgs {
    std::string run_dir;
    int64_t episodes = 5;
    int64_t seed = 2'000'000'000;  // away from the training and training-time evaluation seeds
    RecordingArgs recording;       // --record / --frames: film the evaluated episodes
};

constexpr int64_t kBatch = 100;  // episodes (envs) at a time

// Mean and population sd of returns, mean length and the length-weighted smoothness over all
// batches (Chan et al.'s pairwise update of count, mean and squared deviations).
class EpisodeTotals {
  public:
    void add(const EvalResult& r) {
        const double n = static_cast<double>(r.returns.size()), total = count_ + n;
        const double delta = r.return_mean - mean_;
        m2_ += r.return_std * r.return_std * n + delta * delta * count_ * n / total;
        mean_ += delta * n / total;
        length_sum_ += r.length_mean * n;
        smooth_.add(r.smoothness, r.length_mean * n);
        count_ = total;
    }
    EvalResult result() const {
        EvalResult r;
        r.return_mean = mean_;
        r.return_std = std::sqrt(m2_ / count_);
        r.length_mean = length_sum_ / count_;
        r.smoothness = smooth_.mean();
        return r;
    }

  private:
    double count_ = 0, mean_ = 0, m2_ = 0, length_sum_ = 0;
    SmoothnessAccumulator smooth_;
};

// A fresh env per episode, seeded as the evaluated one: the same episodes, filmed.
void film_and_compare(Agent& agent, const std::string& env, const EnvOptions& env_options,
                      int64_t first, uint64_t seed, const EvalResult& evaluated,
                      render::Recorder& recorder) {
    const auto filmed = film_policy(agent, env, env_options,
                                    static_cast<int64_t>(evaluated.returns.size()), seed, recorder);
    for (size_t i = 0; i < filmed.size(); ++i) {
        if (filmed[i].episode_return != evaluated.returns[i]) {
            std::fprintf(stderr, "warning: filmed episode %lld scored %s, evaluated %s\n",
                         static_cast<long long>(first + static_cast<int64_t>(i)),
                         format_double(filmed[i].episode_return).c_str(),
                         format_double(evaluated.returns[i]).c_str());
        }
    }
}

void run_evaluate(const EvaluateArgs& args) {
    if (args.episodes < 1) {
        throw std::invalid_argument("--episodes must be >= 1 (got " +
                                    std::to_string(args.episodes) + ")");
    }
    if (args.seed < 0) {
        throw std::invalid_argument("--seed must be >= 0 (got " + std::to_string(args.seed) + ")");
    }
    LoadedRun run = [&] {
        try {
            return load_run(args.run_dir);
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(std::string("--run-dir: ") + e.what());
        }
    }();
    const std::string& algo = run.algo;
    const TrainOptions& options = run.options;
    const EnvEntry& env_entry = env_registry().get(run.env);
    const EnvOptions& env_options = run.env_options;
    Agent* agent = run.agent.get();
    // Episodes run kBatch at a time and their rows are printed as each batch ends, so memory
    // stays that of kBatch envs however many episodes are asked for.
    const int batch = static_cast<int>(std::min<int64_t>(args.episodes, kBatch));
    auto eval_env = make_vec_env(run.env, env_options, batch, 1);
    // Before any episode: a bad --record target fails at once.
    std::unique_ptr<render::Recorder> recorder;
    if (args.recording.wanted())
        recorder = make_recorder(args.recording, eval_env->spec(), env_entry.name + "  " + algo);
    std::printf("episode,seed,return,length\n");
    EpisodeTotals totals;
    for (int64_t first = 0; first < args.episodes; first += batch) {
        const int n = static_cast<int>(std::min<int64_t>(batch, args.episodes - first));
        const uint64_t seed = static_cast<uint64_t>(args.seed) + static_cast<uint64_t>(first);
        const EvalResult r = evaluate(*agent, *eval_env, n, seed, options.smoothness_cutoff_hz());
        for (int i = 0; i < n; ++i) {
            std::printf("%lld,%llu,%s,%.0f\n", static_cast<long long>(first + i),
                        static_cast<unsigned long long>(seed + static_cast<uint64_t>(i)),
                        format_double(r.returns[i]).c_str(), r.lengths[i]);
        }
        std::fflush(stdout);
        totals.add(r);
        if (recorder)
            film_and_compare(*agent, env_entry.name, env_options, first, seed, r, *recorder);
    }
    if (recorder) {
        recorder->finish();
        std::fprintf(stderr, "recorded %ld frames (%.3f frames/s) to %s\n", recorder->frames(),
                     recorder->frame_rate().value(),
                     (args.recording.frames.empty() ? args.recording.record : args.recording.frames)
                         .c_str());
    }
    const EvalResult r = totals.result();
    std::fprintf(stderr,
                 "%s on %s, checkpoint at step %lld: return %.2f ± %.2f over %lld episodes, "
                 "length %.1f, action msd %.4f, mean frequency %.2f Hz\n",
                 algo.c_str(), env_entry.name.c_str(), static_cast<long long>(run.step),
                 r.return_mean, r.return_std, static_cast<long long>(args.episodes), r.length_mean,
                 r.smoothness.msd, r.smoothness.mean_freq_hz);
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
    auto args = std::make_shared<EvaluateArgs>();
    auto* cmd = app.add_subcommand(
        "evaluate",
        "deterministic episodes of a run's last checkpoint (episode,seed,return,length)");
    cmd->add_option("--run-dir", args->run_dir, "run folder (with config.ini and checkpoint.pt)")
        ->required();
    cmd->add_option("--episodes", args->episodes, "episodes")->capture_default_str();
    cmd->add_option("--seed", args->seed, "episode k is seeded with seed + k")
        ->capture_default_str();
    add_recording_flags(cmd, args->recording);
    cmd->callback([args, cmd] {
        check_recording_flags(cmd, args->recording, args->recording.wanted());
        run_evaluate(*args);
    });
}

}  // namespace acerac::cli
