// ACER: actor-critic with experience replay, truncated importance weights and geometric
// trajectory lengths (Wawrzynski 2009, "Real-time reinforcement learning by sequential
// actor-critics and experience replay"), as the ACERAC authors coded it as their baseline
// (acerac-notes.md §8). Defaults are the ACERAC paper's appendix table "ACER hyperparameters".
#pragma once

#include <torch/arg.h>
#include <torch/optim/adam.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/agent.h"
#include "acerac/core/mlp.h"
#include "acerac/core/replay.h"

namespace acerac::baselines {

struct AcerOptions {
    TORCH_ARG(double, gamma) = 0.99;              // appendix: all algorithms
    TORCH_ARG(double, action_std) = 0.3;          // appendix: action std. dev. (fixed)
    TORCH_ARG(double, actor_lr) = 1e-5;           // appendix: actor step-size
    TORCH_ARG(double, critic_lr) = 1e-5;          // appendix: critic step-size
    TORCH_ARG(double, lambda) = 0.9;              // appendix: lambda (trajectory lengths)
    TORCH_ARG(double, b) = 2.0;                   // appendix: b (weight truncation)
    TORCH_ARG(int64_t, memory_size) = 1'000'000;  // appendix: memory size
    TORCH_ARG(int64_t, batch_size) = 256;         // appendix: minibatch size
    TORCH_ARG(int64_t, gradient_steps) = 1;       // appendix: gradient steps
    TORCH_ARG(int64_t, learning_starts) = 1000;   // appendix: learning start
    TORCH_ARG(double, bound_penalty) = 1e-3;      // authors' ACER runs: actor_beta_penalty
    // Rewards are multiplied by this for learning (not in the paper or the authors' code: default
    // 1, i.e. off); the critic then learns the scaled V. As ACERAC's reward_scale.
    TORCH_ARG(double, reward_scale) = 1.0;
    TORCH_ARG(std::vector<int64_t>, hidden) = std::vector<int64_t>{256, 256};  // paper: 256-256
    TORCH_ARG(std::string, activation) = "tanh";                               // authors' MLPs

  public:  // TORCH_ARG leaves the section private
    template <typename F>
    void for_each_field(F&& f) {
        f("gamma", gamma_, "discount factor");
        f("action_std", action_std_,
          "fixed standard deviation of the Gaussian policy (paper: 0.3)");
        f("actor_lr", actor_lr_, "actor Adam step-size (paper: 1e-5)");
        f("critic_lr", critic_lr_, "critic Adam step-size (paper: 1e-5)");
        f("lambda", lambda_,
          "trajectory lengths: max length = Geometric(1 - lambda) + 1 (paper: 0.9)");
        f("b", b_, "cumulative density ratios are truncated at b (paper: 2)");
        f("memory_size", memory_size_, "replay memory size in transitions (paper: 1e6)");
        f("batch_size", batch_size_, "trajectories per minibatch (paper: 256)");
        f("gradient_steps", gradient_steps_, "gradient steps per environment step (paper: 1)");
        f("learning_starts", learning_starts_, "environment steps before learning starts");
        f("bound_penalty", bound_penalty_,
          "weight of the squared hinge keeping the policy mean in [-1, 1] (paper: 1e-3)");
        f("reward_scale", reward_scale_, "rewards are multiplied by this for learning (paper: 1)");
        f("hidden", hidden_, "hidden layer sizes of actor and critic (paper: 256,256)");
        f("activation", activation_, "hidden activation: tanh or relu");
    }
    void validate() const;
};

namespace acer {

// Trajectories read from replay: row r of env e's column, steps k = 0..m-1.
struct Trajectories {
    torch::Tensor rows;    // [B, m] int64 storage rows (start + k, wrapped)
    torch::Tensor env;     // [B] int64
    torch::Tensor mask;    // [B, m] float32, 1 for the valid steps k < length
    torch::Tensor length;  // [B] int64, >= 1
};

// Trajectories of at most max_length steps from the given starts. A trajectory ends after a step
// that ended its episode (terminated or truncated), or before the write cursor (the next step in
// the ring would be the oldest data, or not written yet).
Trajectories trajectory_windows(const ReplayStorage& storage, const torch::Tensor& start_rows,
                                const torch::Tensor& envs, int64_t max_length);

// The authors' length draw: numpy's Geometric(1 - lambda) (support 1, 2, ...) plus one, so at
// least 2 and on average 1 / (1 - lambda) + 1 = 11 at lambda 0.9; one length per minibatch.
int64_t sample_max_length(double lambda, torch::Generator& generator);

// w_i = min(prod_{j<=i} rho_j, b) with rho_j = exp(log_ratio_j), zero past the valid steps:
// hard truncation of the cumulative density ratio (notes §8).
torch::Tensor truncated_weights(const torch::Tensor& log_ratio, const torch::Tensor& mask,
                                double b);

// The coefficient d = sum_i gamma^i (r_i + gamma (1 - terminated_i) V(s_{i+1}) - V(s_i)) w_i,
// [B] (notes §8); next_values[i] is V of the observation after step i.
torch::Tensor td_coefficient(const torch::Tensor& rewards, const torch::Tensor& values,
                             const torch::Tensor& next_values, const torch::Tensor& terminated,
                             const torch::Tensor& weights, double gamma);

// Squared hinge on the policy mean outside [-1, 1], summed over dimensions, [B].
torch::Tensor bound_penalty(const torch::Tensor& mean);

}  // namespace acer

class AcerAgent : public Agent {
  public:
    AcerAgent(const AgentContext& context, const AcerOptions& options);

    torch::Tensor act(const torch::Tensor& obs, const torch::Tensor& episode_start,
                      ActMode mode) override;
    void observe(const StepBatch& batch) override;
    bool ready_to_update() const override;
    Metrics update() override;
    void save(torch::serialize::OutputArchive& archive) const override;
    void load(torch::serialize::InputArchive& archive) override;

    const ReplayStorage& replay() const { return replay_; }

  private:
    Metrics gradient_step();
    torch::Tensor log_prob(const torch::Tensor& mean, const torch::Tensor& action) const;

    AcerOptions options_;
    int obs_dim_, act_dim_, num_envs_;

    Mlp actor_{nullptr}, critic_{nullptr};
    std::unique_ptr<torch::optim::Adam> actor_optimizer_, critic_optimizer_;

    ReplayStorage replay_;
    mutable UniformSampler sampler_;  // mutable: its generator accessor is non-const
    torch::Generator generator_;      // action noise
    torch::Tensor pending_mean_;      // A(s_t) of the last kExplore act(), stored by observe()

    int64_t env_steps_ = 0;
    int64_t gradient_steps_ = 0;
};

}  // namespace acerac::baselines
