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

namespace spdlog {
class logger;
}

namespace acerac {

struct TrainOptions {
    TORCH_ARG(int64_t, steps) = 3'000'000;    // env steps in total (paper: 3M)
    TORCH_ARG(int64_t, seed) = 0;             // drives envs, agent and evaluation
    TORCH_ARG(int64_t, eval_every) = 30'000;  // env steps between evaluations (paper: 30k)
    TORCH_ARG(int64_t, eval_episodes) = 5;    // deterministic episodes per evaluation (paper: 5)
    TORCH_ARG(int64_t, num_envs) = 1;         // parallel training envs (paper: 1)
    TORCH_ARG(int64_t, env_threads) = 1;      // threads stepping the envs
    TORCH_ARG(int64_t, update_threads) = 2;   // threads inside an agent's update (same results)
    TORCH_ARG(int64_t, log_every) = 1000;     // env steps between progress.csv rows
    TORCH_ARG(int64_t, checkpoint_every) = 30'000;   // env steps between checkpoints (0: never)
    TORCH_ARG(int64_t, time_scale) = 1;              // K: control step divided by K (Bullet envs)
    TORCH_ARG(bool, rescale_for_time_scale) = true;  // adapt time-dependent options to K
    TORCH_ARG(int64_t, record_every) = 0;  // film an evaluation episode every this many steps
    // The actions' power above this frequency counts as shaking (5 Hz).
    TORCH_ARG(double, smoothness_cutoff_hz) = kDefaultSmoothnessCutoffHz;

  public:                                         // TORCH_ARG leaves the members private
    static constexpr int64_t kMaxEnvs = 1 << 30;  // env slots are ints (and the memory decides)
    static constexpr int64_t kMaxThreads = 1024;
    template <typename F>
    void for_each_field(F&& f) {
        using T = TimeMeaning;
        // The budget stays a count of steps as given: with --time-scale K the same --steps is
        // 1/K of the simulated time (say --steps explicitly to compare equal real time).
        f("steps", steps_, "total environment steps", T::kNone);
        f("seed", seed_, "random seed (env i gets seed + i)", T::kNone);
        f("eval_every", eval_every_, "environment steps between evaluations (paper: 30000)",
          T::kStepCount);
        f("eval_episodes", eval_episodes_, "deterministic episodes per evaluation (paper: 5)",
          T::kNone);
        f("num_envs", num_envs_, "parallel training environments (paper: 1)", T::kNone);
        f("env_threads", env_threads_, "threads stepping the environments", T::kNone);
        f("update_threads", update_threads_,
          "threads an agent's update may use for independent work, e.g. actor and critic "
          "(results do not depend on it; use 1 when several runs share the cores)",
          T::kNone);
        f("log_every", log_every_, "environment steps between progress.csv rows", T::kNone);
        f("checkpoint_every", checkpoint_every_,
          "environment steps between checkpoints (0: only on SIGINT/SIGTERM)", T::kNone);
        f("time_scale", time_scale_, "time-step refinement K >= 1 (Bullet envs)", T::kNone);
        f("record_every", record_every_,
          "film the first evaluation episode into videos/step<S>.mp4 at every evaluation whose "
          "step is a multiple of this (a multiple of --eval-every; 0: never)",
          T::kStepCount);
        f("smoothness_cutoff_hz", smoothness_cutoff_hz_,
          "actions' power above this frequency counts as shaking (results.csv *_hf_power)",
          T::kNone);
        f("rescale_for_time_scale", rescale_for_time_scale_,
          "with --time-scale K, rescale every option by its declared time meaning (step counts "
          "xK, discounts and noise correlations ^(1/K), trace decays 1-(1-x)/K) to keep its "
          "real-time meaning (flags given explicitly are kept)",
          T::kNone);
    }
    void validate() const;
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
