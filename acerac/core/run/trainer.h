// The training loop: collect steps, update on the agent's cadence, evaluate deterministically on a
// separate env, write the run folder, checkpoint and resume. Its parts are in training/:
// evaluation, episode tracker, run-folder writers, checkpoint, stop signals, progress line.
#pragma once

#include <torch/arg.h>

#include <functional>
#include <memory>
#include <string>

#include "acerac/core/agent/agent.h"
#include "acerac/core/run/checkpoint.h"
#include "acerac/core/run/evaluation.h"
#include "acerac/core/run/smoothness.h"
#include "acerac/core/run/time_scale.h"

namespace spdlog {
class logger;
}

namespace acerac {

struct TrainOptions {
    static constexpr int64_t kMaxEnvs = 1 << 30;  // env slots are ints (and the memory decides)
    static constexpr int64_t kMaxThreads = 1024;

    ACERAC_OPTIONS_BEGIN;
    // The budget stays a count of steps as given: with --time-scale K the same --steps is 1/K of
    // the simulated time (say --steps explicitly to compare equal real time).
    ACERAC_OPTION(int64_t, steps, 3'000'000, "total environment steps (paper: 3M)", kNone,
                  Rule::at_least(0));
    ACERAC_OPTION(int64_t, seed, 0, "random seed of envs, agent and evaluation (env i: seed + i)",
                  kNone, Rule::at_least(0));
    ACERAC_OPTION(int64_t, eval_every, 30'000,
                  "environment steps between evaluations (paper: 30000)", kStepCount,
                  Rule::at_least(1));
    // The upper bounds keep every count within what the loop computes with (an int per env
    // slot, a thread per env or update worker) before the memory budget decides.
    ACERAC_OPTION(int64_t, eval_episodes, 5, "deterministic episodes per evaluation (paper: 5)",
                  kNone, Rule::between(1, kMaxEnvs));
    ACERAC_OPTION(int64_t, num_envs, 1, "parallel training environments (paper: 1)", kNone,
                  Rule::between(1, kMaxEnvs));
    ACERAC_OPTION(int64_t, env_threads, 1, "threads stepping the environments", kNone,
                  Rule::between(1, kMaxThreads));
    ACERAC_OPTION(int64_t, update_threads, 2,
                  "threads an agent's update may use for independent work, e.g. actor and critic "
                  "(results do not depend on it; use 1 when several runs share the cores)",
                  kNone, Rule::between(1, kMaxThreads));
    ACERAC_OPTION(int64_t, log_every, 1000, "environment steps between progress.csv rows", kNone,
                  Rule::at_least(1));
    ACERAC_OPTION(int64_t, checkpoint_every, 30'000,
                  "environment steps between checkpoints (0: only on SIGINT/SIGTERM)", kNone,
                  Rule::at_least(0));
    ACERAC_OPTION(int64_t, time_scale, 1,
                  "time-step refinement K: the control step divided by K (Bullet envs)", kNone,
                  Rule::between(1, kMaxTimeScale));
    ACERAC_OPTION(bool, time_feature, false,
                  "append the remaining time 1 - t/T to the observations (sb3-contrib's "
                  "TimeFeatureWrapper, in the zoo settings behind the SB3 table; "
                  "docs/envs.md#time-feature)",
                  kNone, Rule::any());
    ACERAC_OPTION(bool, clip_actions, false,
                  "clip actions to the env's bounds before it steps, so that its reward (the "
                  "locomotion envs' electricity and stall costs) sees the clipped action, as "
                  "RLlib's clip_actions and SB3's PPO; the agent keeps the action it sent "
                  "(default: the raw action, as the ACERAC authors; docs/envs.md#action-clipping)",
                  kNone, Rule::any());
    ACERAC_OPTION(int64_t, record_every, 0,
                  "film the first evaluation episode into videos/step<S>.mp4 at every evaluation "
                  "whose step is a multiple of this (a multiple of --eval-every; 0: never)",
                  kStepCount, Rule::at_least(0));
    ACERAC_OPTION(double, smoothness_cutoff_hz, kDefaultSmoothnessCutoffHz,
                  "actions' power above this frequency counts as shaking (results.csv *_hf_power)",
                  kNone, Rule::positive());
    ACERAC_OPTION(bool, rescale_for_time_scale, true,
                  "with --time-scale K, rescale every option by its declared time meaning (step "
                  "counts xK, discounts and noise correlations ^(1/K), trace decays 1-(1-x)/K) to "
                  "keep its real-time meaning (flags given explicitly are kept)",
                  kNone, Rule::any());
    ACERAC_OPTIONS_END;

    // --steps against --num-envs, --record-every against --eval-every.
    void check() const;
};

struct TrainResult {
    EvalResult last_eval;
    int64_t steps = 0;
    double wall_time_s = 0;    // of the whole run, across resumes
    bool interrupted = false;  // stopped by SIGINT/SIGTERM after writing a checkpoint
};

struct TrainerSetup {
    TrainOptions options;
    std::string algo;      // recorded in checkpoints, checked on resume
    std::string env_name;  // canonical env name
    std::unique_ptr<Agent> agent;
    std::string run_dir;  // must exist
    std::shared_ptr<spdlog::logger> logger;
    bool resume = false;  // continue from run_dir/checkpoint.pt if present
    // The run's first log line (e.g. what runs where), logged once a resumed checkpoint has
    // loaded: a checkpoint refused on resume is then the only line on the console.
    std::string start_line;
    // Called after each evaluation with the step and the seed of its first episode (filming:
    // the CLI's --record-every). It must not change the agent's state.
    std::function<void(Agent& agent, int64_t step, uint64_t first_episode_seed)> after_evaluation;
};

class Trainer {
  public:
    explicit Trainer(TrainerSetup setup);
    TrainResult run();

  private:
    TrainerSetup s_;
};

}  // namespace acerac
