// ACER: actor-critic with experience replay, truncated importance weights and geometric
// trajectory lengths (Wawrzynski 2009, "Real-time reinforcement learning by sequential
// actor-critics and experience replay"), as the ACERAC authors coded it as their baseline
// (docs/baselines.md#acer). Defaults are the ACERAC paper's appendix table "ACER
// hyperparameters".
#pragma once

#include <torch/arg.h>
#include <torch/optim/adam.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/agent/mlp.h"
#include "acerac/core/agent/off_policy.h"
#include "acerac/core/base/thread_pool.h"
#include "acerac/core/noise/noise.h"

namespace acerac::acer {

// Paper values are the ACERAC paper's appendix table "ACER hyperparameters".
struct AcerOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(double, gamma, 0.99, "discount factor (paper: 0.99)", kDiscount, Rule::unit());
    // Paper: action std. dev. 0.3 (fixed), white noise. Only white: ACER's per-step density
    // ratios are wrong under correlated noise (docs/noise.md#acer), which check() refuses.
    ACERAC_OPTION_GROUP(
        NoiseOptions, noise,
        NoiseOptions()
            .noise_std(0.3)
            .gsde_refusal("cannot be gsde for ACER: its truncated weights are products of per-step "
                          "densities, which one exploration matrix shared by many steps no longer "
                          "gives (--algo sac or ppo)")
            .noise_help("exploration noise: white only; ar1, ou, pink and colored are refused "
                        "because ACER's per-step density ratios assume independent noise "
                        "(--algo acerac has exact ones)"));
    ACERAC_OPTION(double, actor_lr, 1e-5, "actor Adam step-size (paper: 1e-5)", kNone,
                  Rule::positive());
    ACERAC_OPTION(double, critic_lr, 1e-5, "critic Adam step-size (paper: 1e-5)", kNone,
                  Rule::positive());
    ACERAC_OPTION(double, lambda, 0.9,
                  "trajectory lengths: max length = Geometric(1 - lambda) + 1 (paper: 0.9)",
                  kTraceDecay, Rule::below_one());
    ACERAC_OPTION(double, b, 2.0, "cumulative density ratios are truncated at b (paper: 2)", kNone,
                  Rule::positive());
    // Paper: memory 1e6, minibatch 256, 1 gradient step per env step, learning starts at 1e3.
    ACERAC_OPTION_GROUP(OffPolicyOptions, off_policy, OffPolicyOptions());
    ACERAC_OPTION(double, bound_penalty, 1e-3,
                  "weight of the squared hinge keeping the policy mean in [-1, 1] (the authors' "
                  "actor_beta_penalty: 1e-3)",
                  kNone, Rule::non_negative());
    // Not in the paper or the authors' code (1: off); the critic then learns the scaled V.
    ACERAC_OPTION(double, reward_scale, 1.0,
                  "rewards are multiplied by this for learning (paper: 1)", kNone,
                  Rule::positive_finite());
    // Paper: 256, 256; the authors' MLPs: tanh.
    ACERAC_OPTION_GROUP(NetworkOptions, network, NetworkOptions());
    ACERAC_OPTIONS_END;

    void check() const;  // white noise only
};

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
// hard truncation of the cumulative density ratio (docs/baselines.md#acer).
torch::Tensor truncated_weights(const torch::Tensor& log_ratio, const torch::Tensor& mask,
                                double b);

// The coefficient d = sum_i gamma^i (r_i + gamma (1 - terminated_i) V(s_{i+1}) - V(s_i)) w_i,
// [B] (docs/baselines.md#acer); next_values[i] is V of the observation after step i.
torch::Tensor td_coefficient(const torch::Tensor& rewards, const torch::Tensor& values,
                             const torch::Tensor& next_values, const torch::Tensor& terminated,
                             const torch::Tensor& weights, double gamma);

// Squared hinge on the policy mean outside [-1, 1], summed over dimensions, [B].
torch::Tensor bound_penalty(const torch::Tensor& mean);

class AcerAgent : public OffPolicyAgent {
  public:
    AcerAgent(const AgentContext& context, const AcerOptions& options);

    // log pi(action | mean) of the fixed-std Gaussian policy, [B].
    torch::Tensor log_prob(const torch::Tensor& mean, const torch::Tensor& action) const;

    // For tests: the coefficient d and the weights of the given trajectories under the current
    // networks (what gradient_step computes before its two losses).
    struct Targets {
        torch::Tensor d;        // [B]
        torch::Tensor weights;  // [B, m]
    };
    Targets targets(const Trajectories& trajectories);

    Mlp& actor() { return actor_; }
    Mlp& critic() { return critic_; }

  private:
    torch::Tensor select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                ActMode mode) override;
    Metrics gradient_step() override;
    void learner_state(StateArchive& state) override;

    AcerOptions options_;
    Mlp actor_{nullptr}, critic_{nullptr};
    std::unique_ptr<torch::optim::Adam> actor_optimizer_, critic_optimizer_;
    std::unique_ptr<NoiseProcess> noise_;      // white, from the exploration stream
    std::unique_ptr<ThreadPool> update_pool_;  // the actor's and the critic's halves of a step
};

}  // namespace acerac::acer
