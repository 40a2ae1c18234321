// acerac evaluate: deterministic episodes of a run's last checkpoint, optionally filmed.
#include <cstdio>
#include <filesystem>

#include "acerac/core/agent.h"
#include "acerac/core/config_file.h"
#include "acerac/core/env_registry.h"
#include "acerac/core/strings.h"
#include "acerac/core/trainer.h"
#include "acerac/core/training/checkpoint.h"
#include "acerac/core/training/evaluation.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"
#include "experiments/cli/recording.h"

namespace fs = std::filesystem;

namespace acerac::cli {

namespace {

struct EvaluateArgs {
    std::string run_dir;
    int64_t episodes = 5;
    int64_t seed = 2'000'000'000;  // away from the training and training-time evaluation seeds
    RecordingArgs recording;       // --record / --frames: film the evaluated episodes
};

void run_evaluate(const EvaluateArgs& args) {
    if (args.episodes < 1) {
        throw std::invalid_argument("--episodes must be >= 1 (got " +
                                    std::to_string(args.episodes) + ")");
    }
    if (args.seed < 0) throw std::invalid_argument("--seed must be >= 0");
    const std::string config = args.run_dir + "/config.ini";
    const std::string checkpoint = Checkpoint::path_in(args.run_dir);
    if (!fs::exists(config)) {
        throw std::invalid_argument("--run-dir: '" + args.run_dir +
                                    "' is not a run folder (no config.ini)");
    }
    if (!fs::exists(checkpoint)) {
        throw std::invalid_argument("--run-dir: '" + args.run_dir + "' has no " + kCheckpointFile +
                                    " (the run wrote none: --checkpoint-every 0, or it was "
                                    "stopped before its first checkpoint)");
    }
    // The run's options, read through the same parser as `train --config`.
    CLI::App holder;
    const ConfigFile file = read_config_file(config);
    std::string algo = file.value("algo"), env = file.value("env");
    TrainOptions options;
    auto factory = agent_registry().get(algo).make_factory();
    bind_options(&holder, options, *factory);
    apply_config(&holder, file, renamed_options(options, factory.get()), {"algo", "env"});
    const EnvEntry& env_entry = env_registry().get(env);
    EnvOptions env_options;
    env_options.time_scale = static_cast<int>(options.time_scale());
    auto eval_env = make_vec_env(env, env_options, static_cast<int>(args.episodes), 1);
    AgentContext context{eval_env->spec(), static_cast<int>(options.num_envs()),
                         static_cast<uint64_t>(options.seed()), 1};
    auto agent = factory->make(context);
    // Before any work: a bad --record target fails at once.
    std::unique_ptr<render::Recorder> recorder;
    if (args.recording.wanted())
        recorder = make_recorder(args.recording, eval_env->spec(), env_entry.name + "  " + algo);

    // The agent alone: the loop's state and the global generator stay as they are.
    CheckpointParts parts;
    parts.agent = agent.get();
    parts.global_rng = false;
    Checkpoint(checkpoint, algo, env_entry.name).load(parts);
    EvalResult r = evaluate(*agent, *eval_env, static_cast<int>(args.episodes),
                            static_cast<uint64_t>(args.seed), options.smoothness_cutoff_hz());
    if (recorder) {
        // A fresh env per episode, seeded as the evaluated one: the same episodes, filmed.
        const auto filmed = film_policy(*agent, env_entry.name, env_options, args.episodes,
                                        static_cast<uint64_t>(args.seed), *recorder);
        recorder->finish();
        for (int64_t i = 0; i < args.episodes; ++i) {
            if (filmed[i].episode_return != r.returns[i]) {
                std::fprintf(stderr, "warning: filmed episode %lld scored %s, evaluated %s\n",
                             static_cast<long long>(i),
                             format_double(filmed[i].episode_return).c_str(),
                             format_double(r.returns[i]).c_str());
            }
        }
        std::fprintf(stderr, "recorded %ld frames (%.3f frames/s) to %s\n", recorder->frames(),
                     recorder->frame_rate().value(),
                     (args.recording.frames.empty() ? args.recording.record : args.recording.frames)
                         .c_str());
    }
    std::printf("episode,seed,return,length\n");
    for (int64_t i = 0; i < args.episodes; ++i) {
        std::printf("%lld,%lld,%s,%.0f\n", static_cast<long long>(i),
                    static_cast<long long>(args.seed + i), format_double(r.returns[i]).c_str(),
                    r.lengths[i]);
    }
    std::fprintf(stderr,
                 "%s on %s, checkpoint at step %lld: return %.2f ± %.2f over %lld episodes, "
                 "length %.1f, action msd %.4f, mean frequency %.2f Hz\n",
                 algo.c_str(), env_entry.name.c_str(), static_cast<long long>(parts.counters.step),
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
