// The training loop: collect steps, update on the agent's cadence, evaluate deterministically on a
// separate env, write the run folder.
#pragma once

#include <torch/arg.h>

#include <memory>
#include <string>

#include "acerac/core/agent.h"
#include "acerac/core/vec_env.h"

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
    TORCH_ARG(int64_t, log_every) = 1000;     // env steps between progress.csv rows
    TORCH_ARG(int64_t, time_scale) = 1;       // K: control step divided by K (Bullet envs)

  public:  // TORCH_ARG leaves the members private
    template <typename F>
    void for_each_field(F&& f) {
        f("steps", steps_, "total environment steps");
        f("seed", seed_, "random seed (env i gets seed + i)");
        f("eval_every", eval_every_, "environment steps between evaluations (paper: 30000)");
        f("eval_episodes", eval_episodes_, "deterministic episodes per evaluation (paper: 5)");
        f("num_envs", num_envs_, "parallel training environments (paper: 1)");
        f("env_threads", env_threads_, "threads stepping the environments");
        f("log_every", log_every_, "environment steps between progress.csv rows");
        f("time_scale", time_scale_, "time-step refinement K >= 1 (Bullet envs)");
    }
    void validate() const;
};

struct EvalResult {
    double return_mean = 0, return_std = 0, length_mean = 0;
    std::vector<double> returns;
    std::vector<double> lengths;
};

// Runs `episodes` deterministic episodes on env (one per env slot; env.num_envs() >= episodes),
// seeding env i with seed + i; the agent's exploration state is untouched.
EvalResult evaluate(Agent& agent, VecEnv& env, int episodes, uint64_t seed);

struct TrainResult {
    EvalResult last_eval;
    int64_t steps = 0;
    double wall_time_s = 0;
};

class Trainer {
  public:
    // run_dir must exist; the trainer writes results.csv, progress.csv and train.log into it.
    Trainer(TrainOptions options, std::string env_name, std::unique_ptr<Agent> agent,
            std::string run_dir, std::shared_ptr<spdlog::logger> logger);
    TrainResult run();

  private:
    TrainOptions options_;
    std::string env_name_;
    std::unique_ptr<Agent> agent_;
    std::string run_dir_;
    std::shared_ptr<spdlog::logger> logger_;
};

// Column names of results.csv, in order.
const std::vector<std::string>& results_columns();

}  // namespace acerac
