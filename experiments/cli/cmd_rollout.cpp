// acerac rollout: fixed policies (random, zero, constant) on any env, or a run's trained policy
// (its deterministic actions, with the run's observation normalisation), one CSV row per episode
// (return, length and the smoothness of its actions); --noise explores around the policy; with
// --record / --frames it also films them (experiments/render).
#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/agent/seeding.h"
#include "acerac/core/base/config_file.h"
#include "acerac/core/base/memory_budget.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/vec_env.h"
#include "acerac/core/noise/noise.h"
#include "acerac/core/run/run_files.h"
#include "acerac/core/run/smoothness.h"
#include "acerac/core/run/time_scale.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"
#include "experiments/cli/recording.h"
#include "experiments/cli/run_loading.h"
#include "experiments/render/recorder.h"

namespace acerac::cli {

namespace {

struct RolloutArgs {
    std::string env;
    std::string policy = "random";
    int64_t episodes = 1;
    int64_t seed = 0;
    int64_t time_scale = 1;
    std::string out;
    RecordingArgs recording;
    bool noisy = false;        // --noise given: explore around the fixed policy
    bool noise_flags = false;  // a --noise-* flag besides --noise
    // gsde only with a run's policy trained with it (explore_with_run); for fixed policies:
    NoiseOptions noise = NoiseOptions().noise_std(0.3).gsde_refusal(
        "cannot be gsde for a fixed policy: gSDE explores through a trained policy's features "
        "(--policy RUN_DIR of a run trained with --noise gsde)");
};

// "random", "zero", "const:V" (V in the normalised action units [-1, 1]) or a run folder.
struct FixedPolicy {
    enum Kind { kRandom, kConstant, kRun } kind = kRandom;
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
    if (std::filesystem::is_directory(text)) return {FixedPolicy::kRun, 0.0};
    throw std::invalid_argument("--policy: unknown policy '" + text +
                                "' (choices: random, zero, const:V, or a run folder)");
}

// --policy RUN_DIR: the run's agent; --env and --time-scale, when given, must be the run's.
LoadedRun load_policy_run(const RolloutArgs& args) {
    LoadedRun run = [&] {
        try {
            return load_run(args.policy);
        } catch (const std::invalid_argument& e) {
            throw std::invalid_argument(std::string("--policy: ") + e.what());
        }
    }();
    if (!args.env.empty() && env_registry().get(args.env).name != run.env) {
        throw std::invalid_argument("--env " + args.env + ": the run in '" + args.policy +
                                    "' was trained on " + run.env + " (leave --env out)");
    }
    if (args.time_scale != 1 && args.time_scale != run.env_options.time_scale) {
        throw std::invalid_argument("--time-scale " + std::to_string(args.time_scale) +
                                    ": the run in '" + args.policy + "' was trained at " +
                                    std::to_string(run.env_options.time_scale) +
                                    " (leave --time-scale out)");
    }
    return run;
}

// The rollout's output: one CSV row per episode (the smoothness columns with the training
// default cutoff, docs/training.md#smoothness), kept until the end so --out is written atomically,
// and the summary of the returns.
class EpisodeTable {
  public:
    void add(int64_t seed, double ret, int64_t length, const SmoothnessStats& smooth) {
        csv_ += std::to_string(rows_) + "," + std::to_string(seed) + "," + format_double(ret) +
                "," + std::to_string(length) + "," + format_double(smooth.msd) + "," +
                format_double(smooth.hf_power_share) + "," + format_double(smooth.mean_freq_hz) +
                "\n";
        sum_ += ret, sum2_ += ret * ret, length_sum_ += static_cast<double>(length);
        ++rows_;
    }
    int64_t rows() const { return rows_; }
    // --out FILE, or stdout without it.
    void write(const std::string& out) const {
        if (out.empty())
            std::fputs(csv_.c_str(), stdout);
        else
            write_file_atomic(out, csv_);
    }
    // "N episodes, return MEAN ± SD, length MEAN".
    std::string summary() const {
        const double n = static_cast<double>(rows_), mean = sum_ / n;
        char line[160];
        std::snprintf(line, sizeof line, "%lld episodes, return %.3f ± %.3f, length %.1f",
                      static_cast<long long>(rows_), mean,
                      std::sqrt(std::max(0.0, sum2_ / n - mean * mean)), length_sum_ / n);
        return line;
    }

  private:
    std::string csv_ =
        "episode,seed,return,length,action_msd,action_hf_power,action_mean_freq_hz\n";
    double sum_ = 0, sum2_ = 0, length_sum_ = 0;
    int64_t rows_ = 0;
};

// --policy RUN_DIR --noise gsde is only the run's own gSDE, unchanged and unfilmed.
void check_gsde_exploration(const RolloutArgs& args) {
    const std::string trained = read_config_file(args.policy + "/config.ini").value("noise");
    if (trained != "gsde") {
        throw std::invalid_argument("--noise gsde: the run in '" + args.policy +
                                    "' explored with " + (trained.empty() ? "white" : trained) +
                                    " noise, so its policy has no trained gSDE (train it with "
                                    "--noise gsde)");
    }
    if (args.noise_flags) {
        throw std::invalid_argument(
            "--noise gsde with a run's policy explores with the run's own gSDE: the --noise-* "
            "flags do not apply");
    }
    if (args.recording.wanted()) {
        throw std::invalid_argument(
            "--record with --noise gsde: a run's gSDE exploration runs its envs side by side and "
            "is not filmed (film its deterministic policy without --noise)");
    }
}

// --policy RUN_DIR --noise gsde: the run's own gSDE exploration. Its exploring state (the acting
// matrices and their redraw clock) lives in the agent, which explores only with the env count it
// was built for: the run's envs step side by side and every step is observed (stored, never
// learned from; normalisation statistics move as in training; nothing is saved). Rows are the
// episodes in the order they end; seed is the ending env's reset seed (--seed + env index). The
// summary line adds the exploration's rms, explored minus deterministic action, for a white
// noise of the same scale (--noise white --noise-std RMS).
void explore_with_run(const RolloutArgs& args, LoadedRun& run) {
    check_gsde_exploration(args);
    const int n = static_cast<int>(run.options.num_envs());
    auto env = make_vec_env(run.env, run.env_options, n, 1);
    env->reset(static_cast<uint64_t>(args.seed));
    const EnvSpec& spec = env->spec();
    const int d = spec.act_dim;
    std::vector<std::vector<float>> actions(n);
    EpisodeTable table;
    double squares = 0, count = 0;
    while (table.rows() < args.episodes) {
        const torch::Tensor obs = env->obs().clone(), start = env->episode_start().clone();
        const torch::Tensor a = run.agent->act(obs, start, ActMode::kExplore).clone().contiguous();
        const torch::Tensor mean = run.agent->act(obs, start, ActMode::kDeterministic);
        squares += (a - mean).pow(2).sum().item<double>();
        count += static_cast<double>(n) * d;
        const float* ap = a.data_ptr<float>();
        for (int i = 0; i < n; ++i)
            actions[i].insert(actions[i].end(), ap + i * d, ap + (i + 1) * d);
        const StepBatch& batch = env->step(a);
        run.agent->observe(batch);
        for (int i = 0; i < n && table.rows() < args.episodes; ++i) {
            if (!batch.terminated[i].item<bool>() && !batch.truncated[i].item<bool>()) continue;
            table.add(
                args.seed + i, batch.episode_return[i].item<double>(),
                batch.episode_length[i].item<int64_t>(),
                action_smoothness(actions[i], d, spec.control_dt, kDefaultSmoothnessCutoffHz));
            actions[i].clear();
        }
    }
    table.write(args.out);
    std::fprintf(stderr, "%s %s + its gSDE: %s, exploration rms %.6g\n", spec.name.c_str(),
                 args.policy.c_str(), table.summary().c_str(), std::sqrt(squares / count));
}

// Normalised actions in [-1, 1] onto the env's bounds, as the VecEnv maps them, so a rollout's
// returns are those of a VecEnv rollout.
class ActionMap {
  public:
    explicit ActionMap(const EnvSpec& spec) : scale_(spec.act_dim), offset_(spec.act_dim) {
        for (int j = 0; j < spec.act_dim; ++j) {
            const double lo = spec.action_low[j], hi = spec.action_high[j];
            if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo) {
                throw std::invalid_argument("env " + spec.name + " has an unbounded action space");
            }
            scale_[j] = 0.5 * (hi - lo);
            offset_[j] = 0.5 * (hi + lo);
        }
    }
    void apply(const std::vector<float>& action, std::vector<double>& env_action) const {
        for (size_t j = 0; j < action.size(); ++j)
            env_action[j] = offset_[j] + scale_[j] * static_cast<double>(action[j]);
    }

  private:
    std::vector<double> scale_, offset_;
};

// What acts at each step: the run's deterministic policy (its normalisation, frozen, included)
// or the fixed policy, plus the exploration noise in normalised units from its own seeded stream.
class RolloutActor {
  public:
    RolloutActor(const RolloutArgs& args, const FixedPolicy& policy, LoadedRun* run,
                 const EnvSpec& spec)
        : policy_(policy),
          run_(run),
          obs_dim_(spec.obs_dim),
          rng_(static_cast<uint64_t>(args.seed)) {
        if (args.noisy) {
            args.noise.validate();
            noise_ = make_noise(
                args.noise, 1, spec.act_dim, spec.control_dt, spec.max_episode_steps,
                make_generator(static_cast<uint64_t>(args.seed), SeedStream::kExploration));
        }
    }
    void act(std::vector<float>& obs, bool first_step, std::vector<float>& action) {
        const torch::Tensor& start = first_step ? episode_start_ : mid_episode_;
        torch::Tensor xi;
        if (noise_) xi = noise_->sample(start).contiguous();
        torch::Tensor run_action;
        if (run_) {
            const torch::Tensor o = torch::from_blob(obs.data(), {1, obs_dim_}).clone();
            run_action = run_->agent->act(o, start, ActMode::kDeterministic)
                             .to(torch::kFloat32)
                             .contiguous();
        }
        for (size_t j = 0; j < action.size(); ++j) {
            action[j] = run_                                   ? run_action.data_ptr<float>()[j]
                        : policy_.kind == FixedPolicy::kRandom ? uniform_(rng_)
                                                               : static_cast<float>(policy_.value);
            if (noise_) action[j] += xi.data_ptr<float>()[j];
        }
    }

  private:
    FixedPolicy policy_;
    LoadedRun* run_;
    int64_t obs_dim_;
    std::unique_ptr<NoiseProcess> noise_;
    std::mt19937_64 rng_;
    std::uniform_real_distribution<float> uniform_{-1.0f, 1.0f};
    torch::Tensor episode_start_ = torch::ones({1}, torch::kBool);
    torch::Tensor mid_episode_ = torch::zeros({1}, torch::kBool);
};

struct Episode {
    double ret = 0.0;
    int64_t length = 0;
    std::vector<float> actions;  // [length x act_dim], normalised units
};

// One episode of one env stepped directly, from reset(seed) to its end, filmed when recording.
Episode play_episode(Env& env, RolloutActor& actor, const ActionMap& map, uint64_t seed,
                     render::Recorder* recorder) {
    const EnvSpec& spec = env.spec();
    std::vector<float> action(spec.act_dim), obs(spec.obs_dim);
    std::vector<double> env_action(spec.act_dim);
    Episode episode;
    env.reset(seed, obs.data());
    if (recorder) recorder->begin_episode(env);
    for (;;) {
        actor.act(obs, episode.length == 0, action);
        map.apply(action, env_action);
        episode.actions.insert(episode.actions.end(), action.begin(), action.end());
        const StepOutcome out = env.step(env_action.data(), obs.data());
        episode.ret += out.reward;
        ++episode.length;
        if (recorder) recorder->after_step(env, action.data(), out.reward);
        if (out.terminated || out.truncated) return episode;
    }
}

void check_rollout_args(const RolloutArgs& args) {
    if (args.episodes < 1) {
        throw std::invalid_argument("--episodes must be >= 1 (got " +
                                    std::to_string(args.episodes) + ")");
    }
    if (args.seed < 0) {
        throw std::invalid_argument("--seed must be >= 0 (got " + std::to_string(args.seed) + ")");
    }
    // The rows are kept until the end (--out is written atomically): ~120 bytes each.
    constexpr double kRowBytes = 120;
    require_memory(static_cast<double>(args.episodes) * kRowBytes,
                   "--episodes " + std::to_string(args.episodes) + ": the rollout's rows",
                   std::to_string(args.episodes) + " x " + format_bytes(kRowBytes));
}

void run_rollout(const RolloutArgs& args) {
    check_rollout_args(args);
    const FixedPolicy policy = parse_policy(args.policy);
    EnvOptions options;
    options.time_scale = checked_time_scale(args.time_scale);
    // A run's policy acts on the run's env, as the run made it (time scale included).
    std::optional<LoadedRun> run;
    if (policy.kind == FixedPolicy::kRun) {
        run = load_policy_run(args);
        if (args.noisy && args.noise.gsde()) return explore_with_run(args, *run);
        options = run->env_options;
    }
    std::unique_ptr<Env> env = env_registry().make(run ? run->env : args.env, options);
    const EnvSpec& spec = env->spec();
    const ActionMap map(spec);
    RolloutActor actor(args, policy, run ? &*run : nullptr, spec);
    std::unique_ptr<render::Recorder> recorder;
    if (args.recording.wanted())
        recorder = make_recorder(args.recording, spec,
                                 spec.name + "  " + args.policy +
                                     (args.noisy ? " + " + args.noise.noise() + " noise" : ""));
    EpisodeTable table;
    for (int64_t ep = 0; ep < args.episodes; ++ep) {
        const uint64_t seed = static_cast<uint64_t>(args.seed + ep);
        const Episode episode = play_episode(*env, actor, map, seed, recorder.get());
        table.add(static_cast<int64_t>(seed), episode.ret, episode.length,
                  action_smoothness(episode.actions, spec.act_dim, spec.control_dt,
                                    kDefaultSmoothnessCutoffHz));
    }
    if (recorder) recorder->finish();
    table.write(args.out);
    std::fprintf(stderr, "%s %s: %s\n", spec.name.c_str(), args.policy.c_str(),
                 table.summary().c_str());
    if (recorder) {
        std::fprintf(stderr, "recorded %ld frames (every %d steps, %.3f frames/s) to %s\n",
                     recorder->frames(), recorder->frame_skip(), recorder->frame_rate().value(),
                     (args.recording.frames.empty() ? args.recording.record : args.recording.frames)
                         .c_str());
    }
}

}  // namespace

void add_rollout_command(CLI::App& app) {
    auto args = std::make_shared<RolloutArgs>();
    auto* cmd = app.add_subcommand(
        "rollout",
        "run episodes of a fixed policy (with --noise: exploring around it); writes "
        "episode,seed,return,length and the actions' smoothness "
        "(action_msd,action_hf_power,action_mean_freq_hz) per episode");
    cmd->add_option("--env", args->env,
                    "environment name (see `acerac envs`); required but for a run's policy, "
                    "which acts on the run's env");
    cmd->add_option("--policy", args->policy,
                    "random (uniform in [-1,1]), zero, const:V (V in normalised units), or a run "
                    "folder: its last checkpoint's deterministic actions")
        ->capture_default_str();
    cmd->add_option("--episodes", args->episodes, "number of episodes")->capture_default_str();
    cmd->add_option("--seed", args->seed, "episode k is seeded with seed + k")
        ->capture_default_str();
    cmd->add_option("--time-scale", args->time_scale,
                    "time-step refinement K >= 1; the noise options keep their real-time meaning "
                    "as in train (alpha -> alpha^(1/K), chunk x K) unless given explicitly")
        ->capture_default_str();
    cmd->add_option("--out", args->out, "CSV file to write (default: stdout)");
    add_recording_flags(cmd, args->recording);
    CliBinder noise_binder(cmd, "Exploration noise (added to the policy's action)");
    visit_options(args->noise, noise_binder);
    cmd->callback([args, cmd] {
        check_recording_flags(cmd, args->recording, args->recording.wanted());
        if (args->env.empty() && parse_policy(args->policy).kind != FixedPolicy::kRun) {
            throw std::invalid_argument("--env is required (but for --policy RUN_DIR)");
        }
        args->noisy = cmd->count("--noise") > 0;
        for (const char* flag : {"--noise-std", "--noise-alpha", "--noise-theta", "--noise-beta",
                                 "--noise-reset", "--noise-chunk"}) {
            if (cmd->count(flag) && !args->noisy)
                throw std::invalid_argument(std::string(flag) + " needs --noise");
            args->noise_flags = args->noise_flags || cmd->count(flag) > 0;
        }
        // The same process as `train --time-scale K` would explore with (docs/training.md).
        rescale_for_time_scale(args->noise, args->time_scale, explicit_fields(*cmd));
        run_rollout(*args);
    });
}

}  // namespace acerac::cli
