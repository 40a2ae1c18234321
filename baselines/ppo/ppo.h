// Proximal Policy Optimisation, clip variant (Schulman et al. 2017, arXiv 1707.06347), with
// generalised advantage estimation (Schulman et al. 2016, arXiv 1506.02438). Defaults are the
// ACERAC paper's appendix table "PPO hyperparameters"; the value clipping and the losses follow
// RLlib's PPO, which produced the paper's PPO curves. By default the appendix's target KL 0.01
// stops the epoch loop early (as SB3 and CleanRL do); `--kl-mode penalty` uses it as RLlib did,
// as the target of an adaptive KL penalty, and `--advantage-norm batch` and `--log-std state`
// give RLlib's other defaults (docs/baselines.md#ppo-as-rllib-ran-it).
#pragma once

#include <torch/arg.h>
#include <torch/optim/adam.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/agent/mlp.h"
#include "acerac/core/agent/on_policy.h"
#include "acerac/core/noise/gsde.h"
#include "acerac/core/noise/noise.h"

namespace acerac::ppo {

// Paper values are the ACERAC paper's appendix table "PPO hyperparameters"; RLlib's are the
// defaults of the library that produced the paper's PPO curves.
struct PpoOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(double, gamma, 0.99, "discount factor (paper: 0.99)", kDiscount, Rule::unit());
    ACERAC_OPTION(double, gae_lambda, 0.95, "GAE lambda (paper: 0.95)", kTraceDecay, Rule::unit());
    ACERAC_OPTION(bool, bootstrap_at_truncation, true,
                  "a step cut by the time limit bootstraps with V(final obs) (default, "
                  "docs/glossary.md); false counts it as terminal, as SB3 before 1.4 and RLlib 0.8 "
                  "did in the published runs (for ablations; --time-feature then shows the time)",
                  kNone, Rule::any());
    ACERAC_OPTION(double, lr, 3e-4, "Adam step-size (paper: 3e-4)", kNone, Rule::positive());
    ACERAC_OPTION(double, adam_eps, 1e-8,
                  "Adam epsilon (LibTorch's default 1e-8; SB3's PPO and so the zoo: 1e-5)", kNone,
                  Rule::positive());
    ACERAC_OPTION_GROUP(OnPolicyOptions, on_policy, OnPolicyOptions());  // paper: horizon 2048
    ACERAC_OPTION(int64_t, batch_size, 64, "minibatch size (paper: 64)", kNone, Rule::at_least(1),
                  "minibatch_size");
    ACERAC_OPTION(int64_t, epochs, 10, "passes over each rollout (paper: 10)", kNone,
                  Rule::at_least(1));
    ACERAC_OPTION(double, clip, 0.2, "policy ratio clipping coefficient (paper: 0.2)", kNone,
                  Rule::positive());
    ACERAC_OPTION(int64_t, clip_decay_steps, 0,
                  "env steps over which the clip decays linearly to 0, as SB3's lin_ schedules "
                  "(0 = constant; the zoo's Hopper and Walker2D: their 2e6 steps)",
                  kStepCount, Rule::at_least(0));
    ACERAC_OPTION(double, vf_clip, 10.0,
                  "value prediction clipping around the old value (paper: 10; 0 = off, a plain "
                  "squared error as SB3's default)",
                  kNone, Rule::non_negative());
    ACERAC_OPTION(std::string, kl_mode, "stop",
                  "what the target KL does: stop (end the epochs early) or penalty (RLlib: "
                  "adaptive KL penalty in the loss)",
                  kNone, Rule::one_of({"stop", "penalty"}));
    ACERAC_OPTION(double, target_kl, 0.01,
                  "target KL (paper: 0.01). stop: no further epoch after one whose last "
                  "minibatch's approximate KL exceeds it (0 = off); penalty: the coefficient "
                  "grows x1.5 above twice it and shrinks x0.5 below half of it",
                  kNone, Rule::non_negative());
    ACERAC_OPTION(double, kl_coeff, 0.2,
                  "penalty mode: initial coefficient of the KL(old || new) penalty, adapted after "
                  "every update (RLlib: 0.2)",
                  kNone, Rule::non_negative_finite());
    ACERAC_OPTION(double, vf_coef, 1.0, "weight of the value loss (RLlib vf_loss_coeff: 1)", kNone,
                  Rule::non_negative());
    ACERAC_OPTION(double, ent_coef, 0.0, "weight of the entropy bonus (RLlib entropy_coeff: 0)",
                  kNone, Rule::non_negative());
    ACERAC_OPTION(double, init_log_std, 0.0,
                  "initial log standard deviation (state: added to the network's log-std output)",
                  kNone, Rule::finite());
    ACERAC_OPTION(std::string, log_std, "free",
                  "policy log standard deviation: free (learned, one per action dimension) or "
                  "state (output by the policy network, RLlib's default free_log_std=False)",
                  kNone, Rule::one_of({"free", "state"}));
    ACERAC_OPTION(double, max_grad_norm, 0.0,
                  "clip the global gradient norm to this (0 = off, as RLlib)", kNone,
                  Rule::non_negative());
    // Also takes the old boolean's true and false (check()).
    ACERAC_OPTION(std::string, advantage_norm, "minibatch",
                  "standardise advantages: minibatch (each minibatch, SB3 and CleanRL), batch (the "
                  "whole rollout once, RLlib's standardize_fields) or none",
                  kNone, Rule::any(), "normalize_advantages");
    // Not in the appendix (1: off); the value function then learns the scaled V, so vf_clip is
    // in scaled units.
    ACERAC_OPTION(double, reward_scale, 1.0,
                  "rewards are multiplied by this for learning (paper: 1)", kNone,
                  Rule::positive_finite());
    // Paper: 256, 256; RLlib's fully connected default: tanh.
    ACERAC_OPTION_GROUP(NetworkOptions, network, NetworkOptions());
    ACERAC_OPTION(std::string, init, "normc",
                  "weight initialisation: normc (RLlib's: hidden rows of norm 1, output rows of "
                  "norm 0.01, zero biases) or torch (LibTorch's default Linear init, as SB3 with "
                  "ortho_init=False)",
                  kNone, Rule::one_of({"normc", "torch"}));
    // The behaviour noise ε of a = mean + std·ε (white: the paper's PPO). With a correlated
    // process the per-step ratio π_new/π_old is only an approximation (docs/noise.md#ppo).
    ACERAC_OPTION_GROUP(
        NoiseOptions, noise,
        NoiseOptions().unit_std(true).allows_gsde(true).sde_log_std_init(0.0).noise_help(
            "behaviour noise epsilon of a = mean + std * epsilon: white, ar1, ou, "
            "pink or colored (unit variance); with correlated noise the per-step "
            "probability ratio is an approximation (docs/noise.md#ppo); or gsde, "
            "state-dependent exploration, exact per state (docs/noise.md#gsde)"));
    ACERAC_OPTIONS_END;

    // A minibatch fits in a rollout; the penalty mode needs a target; advantage_norm's values.
    void check() const;
};

// GAE (Schulman et al. 2016, eq. 16) over a rollout [T, N]:
//   delta_t = r_t + gamma * (1 - terminated_t) * V(s'_t) - V(s_t)
//   A_t = delta_t + gamma * lambda * (1 - ended_t) * A_{t+1},   A_T = 0 past the horizon,
// where s'_t is the next observation (the true final one at episode ends), so a truncated step
// bootstraps with V(final obs) while its episode still ends the recursion (ended = terminated or
// truncated). The last row bootstraps with V(s'_{T-1}) as any other step. With
// bootstrap_at_truncation false, `terminated` is passed as `ended`: no step that ends bootstraps.
torch::Tensor compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                          const torch::Tensor& next_values, const torch::Tensor& terminated,
                          const torch::Tensor& ended, double gamma, double lambda);

// Clipped surrogate (Schulman et al. 2017, eq. 7), as a loss to minimise:
// -mean(min(ratio * A, clip(ratio, 1 - eps, 1 + eps) * A)).
torch::Tensor clipped_policy_loss(const torch::Tensor& ratio, const torch::Tensor& advantages,
                                  double clip);

// RLlib's value loss: mean(max((V - R)^2, (V_old + clip(V - V_old, -c, c) - R)^2)); with c = 0
// the plain mean((V - R)^2) (SB3's clip_range_vf None).
torch::Tensor clipped_value_loss(const torch::Tensor& values, const torch::Tensor& old_values,
                                 const torch::Tensor& returns, double clip);

// KL(old || new) estimated from samples of the old policy: mean((r - 1) - log r), r = p_new/p_old
// (non-negative, unbiased; Schulman's "approximating KL divergence" note).
torch::Tensor approx_kl(const torch::Tensor& log_ratio);

// Diagonal Gaussian log-density summed over action dimensions, [B].
torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                const torch::Tensor& action);

// Entropy of a diagonal Gaussian, sum_j (log s_j + (1 + log 2 pi) / 2) over the last dimension.
torch::Tensor gaussian_entropy(const torch::Tensor& log_std);

// KL(p || q) of two diagonal Gaussians in closed form, summed over action dimensions, [B]:
// sum_j log(s_q / s_p) + (s_p^2 + (m_p - m_q)^2) / (2 s_q^2) - 1/2. The penalty mode's term, with
// p the rollout's policy and q the current one (RLlib's prev_dist.kl(curr_dist)).
torch::Tensor gaussian_kl(const torch::Tensor& mean_p, const torch::Tensor& log_std_p,
                          const torch::Tensor& mean_q, const torch::Tensor& log_std_q);

// RLlib's adaptive KL coefficient, applied once per update with the update's measured mean KL:
// x1.5 if kl > 2 * target, x0.5 if kl < target / 2, else unchanged.
double adapt_kl_coeff(double coeff, double kl, double target);

// Advantage standardisation (option advantage_norm). "true" and "false" are the values of the
// option it replaced, normalize_advantages, and mean minibatch and none.
enum class AdvantageNorm { kNone, kMinibatch, kBatch };
AdvantageNorm parse_advantage_norm(const std::string& value);
// Per minibatch: (A - mean) / (std + 1e-8), unbiased std; a single row is left as it is.
torch::Tensor standardize_minibatch(const torch::Tensor& advantages);
// Over the whole rollout, RLlib's rule: (A - mean) / max(std, 1e-4), population std.
torch::Tensor standardize_batch(const torch::Tensor& advantages);

// The advantages and returns of one rollout under the current value function (what the update
// optimises towards), [T * N] each, rows in time order.
struct Advantages {
    torch::Tensor advantages;
    torch::Tensor returns;
    torch::Tensor old_values;
};

class PpoAgent : public OnPolicyAgent {
  public:
    PpoAgent(const AgentContext& context, const PpoOptions& options);

    // The policy's Gaussian at these observations: mean [B, d] and log-std ([d] when free,
    // [B, d] when state-dependent or with gSDE, whose per-state std is docs/noise.md#gsde's).
    struct Distribution {
        torch::Tensor mean;
        torch::Tensor log_std;
    };
    Distribution distribution(const torch::Tensor& obs);
    StateDependentNoise* gsde() { return sde_.get(); }  // null unless --noise gsde
    const GsdeActing* gsde_acting() const { return sde_acting_.get(); }

    // For tests.
    Mlp& policy() { return policy_; }
    Mlp& value() { return value_; }
    torch::Tensor& log_std() { return log_std_; }  // undefined with log_std "state"
    double kl_coeff() const { return kl_coeff_; }  // the penalty's current coefficient
    Advantages advantages(const ReplayStorage& rollout);

  private:
    torch::Tensor select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                ActMode mode) override;
    Metrics learn_from_rollout(const ReplayStorage& rollout) override;
    struct UpdateBatch;     // the rollout as the epochs read it
    struct MinibatchStats;  // one minibatch's losses and diagnostics
    UpdateBatch update_batch(const ReplayStorage& rollout);
    // One clipped-surrogate step on the rows idx of the batch (docs/baselines.md#ppo).
    MinibatchStats minibatch_step(const UpdateBatch& batch, const torch::Tensor& idx,
                                  double kl_coeff);
    void learner_state(StateArchive& state) override;

    PpoOptions options_;
    Mlp policy_{nullptr}, value_{nullptr};
    // Whether the std depends on the state: a log-std output, or gSDE.
    bool per_state_std() const { return state_log_std_ || sde_ != nullptr; }

    bool penalty_ = false, state_log_std_ = false;
    AdvantageNorm advantage_norm_ = AdvantageNorm::kMinibatch;
    torch::Tensor log_std_;  // [act_dim], with log_std "free" only
    double kl_coeff_ = 0;    // penalty mode: learner state, checkpointed
    std::unique_ptr<torch::optim::Adam> optimizer_;
    std::unique_ptr<NoiseProcess> noise_;  // behaviour ε, from the exploration stream (not gSDE)
    std::unique_ptr<StateDependentNoise> sde_;  // --noise gsde: log σ, trained with the policy
    std::unique_ptr<GsdeActing> sde_acting_;    // the envs' exploration matrices
};

}  // namespace acerac::ppo
