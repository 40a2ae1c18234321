// ACERAC: Actor-Critic with Experience Replay and Autocorrelated aCtions (Szulc, Łyskawa,
// Wawrzyński, ICONIP 2020), as the paper's Section 4 defines it; the maths and every choice
// below are in docs/acerac.md. Equation numbers are the paper's printed ones.
//
// Decisions (docs/acerac.md#implementation-choices): row r of a minibatch holds window r (the
// authors' broadcast bug is not reproduced); the executed noise really is AR(1) per env; ξ is
// redrawn at every episode start, truncations included, and the first step of every episode uses Ω0
// with μ = η = 0; the estimate ξ̂ = a_{i-1} − A(s_{i-1}; θ) is a constant; TD terms and density
// ratios are constants in both losses; truncations bootstrap V, terminations give V = 0.
//
// `critic = noise-value` selects the authors' later variant (noise-value critic W(s, u), one
// full-window TD term): acerac/algorithm/noise_value_critic.h,
// docs/acerac.md#the-noise-value-critic-variant.
#pragma once

#include <torch/arg.h>
#include <torch/optim/adam.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "acerac/algorithm/window_sampler.h"
#include "acerac/core/agent/mlp.h"
#include "acerac/core/agent/off_policy.h"
#include "acerac/core/base/thread_pool.h"
#include "acerac/core/noise/ar1.h"

namespace acerac::algorithm {

// Hyperparameters; defaults are the paper's Table 1 (docs/acerac.md#hyperparameters) unless
// said otherwise. Per-env values (Hopper σ, Walker2D step-sizes) live in
// acerac/algorithm/configs/<Env>.ini.
struct AceracOptions {
    ACERAC_OPTIONS_BEGIN;
    // The noise-value critic's settings are configs/noise-value/
    // (docs/acerac.md#the-noise-value-critic-variant).
    ACERAC_OPTION(std::string, critic, "value",
                  "value: V(s), the mean over every window prefix (paper); noise-value: W(s, u), "
                  "one full-window term (the authors' later variant)",
                  kNone, Rule::one_of({"value", "noise-value"}));
    // Table 1: AR(1) with α 0.5 and σ 0.4, C = σ²I (Hopper σ 0.3); any Markov process (white =
    // α 0, ar1, ou) has exact window densities (docs/noise.md#acerac), which check() requires.
    ACERAC_OPTION_GROUP(
        NoiseOptions, noise,
        NoiseOptions()
            .noise("ar1")
            .noise_alpha(0.5)
            .noise_std(0.4)
            .old_name_alpha(true)
            .gsde_refusal("cannot be gsde for ACERAC: its window densities are those of a Markov "
                          "noise that does not depend on the state (--algo sac or ppo)")
            .noise_help(
                "exploration noise: white (= ar1 with alpha 0), ar1 or ou, with exact window "
                "densities; pink/colored are refused (not Markov, docs/noise.md#acerac)"));
    ACERAC_OPTION(int64_t, window_length, 4, "longest replayed action sequence tau (paper: 4)",
                  kStepCount, Rule::at_least(1), "tau");
    ACERAC_OPTION(double, b, 2.0,
                  "soft truncation psi_b(x) = b tanh(x / b) of density ratios (paper: 2)", kNone,
                  Rule::positive_finite());
    ACERAC_OPTION(double, actor_lr, 3e-5, "actor Adam step-size (paper: 3e-5, Walker2D 5e-5)",
                  kNone, Rule::positive_finite());
    ACERAC_OPTION(double, critic_lr, 6e-5, "critic Adam step-size (paper: 6e-5, Walker2D 1e-4)",
                  kNone, Rule::positive_finite());
    // Table 1: memory 1e6, minibatch 256 windows, 1 gradient step per env step, learning starts
    // after 1e3 steps.
    ACERAC_OPTION_GROUP(OffPolicyOptions, off_policy, OffPolicyOptions());
    ACERAC_OPTION(double, gamma, 0.99, "discount factor (paper: 0.99)", kDiscount, Rule::unit());
    ACERAC_OPTION(double, bound_penalty, 1e-3,
                  "coefficient beta of the squared-hinge bound penalty (the authors' code: 1e-3)",
                  kNone, Rule::non_negative_finite());
    // The authors': 256, 256, tanh.
    ACERAC_OPTION_GROUP(NetworkOptions, network, NetworkOptions());
    // The Keras default the authors ran with; torch's own default is 1e-8.
    ACERAC_OPTION(double, adam_eps, 1e-7, "Adam epsilon (Keras default 1e-7, as the authors)",
                  kNone, Rule::positive_finite());
    // Not in the paper or the authors' code (1: off). The critic then learns the scaled V.
    ACERAC_OPTION(double, reward_scale, 1.0,
                  "rewards are multiplied by this for learning (paper: 1)", kNone,
                  Rule::positive_finite());
    ACERAC_OPTIONS_END;

    // A non-Markov --noise gets a one-line reason.
    void check() const;
    bool noise_value_critic() const { return critic_ == "noise-value"; }
};

// ---- What one gradient step consumes and produces (exposed for the maths tests) ----

// A minibatch of windows gathered from the replay, in the networks' dtype. k = 0..τ-1 is the
// position in the window starting at i; positions k >= L are padding.
struct WindowBatch {
    torch::Tensor obs;          // [B, τ, obs_dim] s_{i+k}
    torch::Tensor action;       // [B, τ, d] a_{i+k} as executed (unclipped)
    torch::Tensor mean;         // [B, τ, d] A_{i+k} = A(s_{i+k}; θ at acting time)
    torch::Tensor reward;       // [B, τ] r_{i+k}
    torch::Tensor next_obs;     // [B, τ, obs_dim] s_{i+k+1}, the true final obs at episode ends
    torch::Tensor terminated;   // [B, τ] 1 where s_{i+k+1} is terminal (V = 0), else 0
    torch::Tensor valid;        // [B, τ] 1 for k < L, else 0
    torch::Tensor has_prev;     // [B] 1 if s_{i-1} is in the same episode, else 0
    torch::Tensor prev_obs;     // [B, obs_dim] s_{i-1} (ignored where has_prev = 0)
    torch::Tensor prev_action;  // [B, d] a_{i-1}
    torch::Tensor prev_mean;    // [B, d] A_{i-1}
};

WindowBatch gather_window_batch(const ReplayStorage& storage, const Windows& windows);

struct LossConstants {
    double alpha = 0.5, sigma = 0.4, gamma = 0.99, b = 2.0, bound_penalty = 1e-3;
    double reward_scale = 1.0;
};

struct AceracLosses {
    torch::Tensor actor;    // scalar; its gradient is −Δθ of the actor update (eq. 14)
    torch::Tensor critic;   // scalar; its gradient is −Δν of the critic update (eq. 15)
    torch::Tensor td;       // [B, τ] detached: column n-1 is the n-step TD (eq. 13)
    torch::Tensor psi;      // [B, τ] detached: ψ_b of the n-step density ratio
    torch::Tensor d;        // [B, τ] detached: dⁿ = TD·ψ, zero for n > L
    torch::Tensor penalty;  // scalar, the bound penalty's share of the actor loss
    // Diagnostics, all detached.
    torch::Tensor log_ratio;  // [B, τ] ln(φ_now/φ_then) of every prefix
    torch::Tensor value;      // [B] V(s_i; ν)
    torch::Tensor mean_now;   // [B, τ, d] A(s_{i+k}; θ)
};

// The actor's and the critic's halves of a gradient step share no parameters (every cross term
// is a constant), so the update can compute them on two threads; acerac_losses runs them in turn.
struct ActorTerms {
    torch::Tensor mean_now;      // [B, τ, d] A(s_{i+k}; θ), differentiable
    torch::Tensor log_phi_now;   // [B, τ] ln φ of every prefix under θ (up to a constant)
    torch::Tensor log_phi_then;  // [B, τ] the same under the acting-time means, a constant
    torch::Tensor penalty;       // scalar β·L(s, θ), differentiable
};
ActorTerms actor_terms(Mlp& actor, const WindowBatch& batch, const Ar1Precisions& precisions,
                       const LossConstants& constants);

struct CriticTerms {
    torch::Tensor value_start;  // [B] V(s_i; ν), differentiable
    torch::Tensor value_next;   // [B, τ] V(s_{i+k+1}), 0 where that state is terminal; a constant
};
CriticTerms critic_terms(Mlp& critic, const WindowBatch& batch);

// Shared by both critics. ψ_b(φ_now/φ_then) of every prefix, [B, τ], a constant (eq. 13, second
// factor).
torch::Tensor soft_truncated_ratios(const ActorTerms& actor, double b);
// Σ_{k<n} γ^k c r_{i+k} for every prefix n = 1..τ, [B, τ] (eq. 13's rewards; padding is zero).
torch::Tensor discounted_returns(const WindowBatch& batch, const LossConstants& constants);

AceracLosses combine_terms(const ActorTerms& actor, const CriticTerms& critic,
                           const WindowBatch& batch, const LossConstants& constants);

AceracLosses acerac_losses(Mlp& actor, Mlp& critic, const WindowBatch& batch,
                           const Ar1Precisions& precisions, const LossConstants& constants);

// ---- The agent ----

class AceracAgent : public OffPolicyAgent {
  public:
    AceracAgent(const AgentContext& context, const AceracOptions& options);

    Mlp& actor() { return actor_; }
    Mlp& critic() { return critic_; }
    const Ar1Noise& noise() const { return *noise_->markov(); }
    LossConstants loss_constants() const;
    const Ar1Precisions& precisions() const { return precisions_; }

  private:
    torch::Tensor select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                ActMode mode) override;
    Metrics gradient_step() override;
    Metrics noise_value_gradient_step(const WindowBatch& batch, const LossConstants& constants);
    void learner_state(StateArchive& state) override;

    AceracOptions options_;
    Mlp actor_, critic_;  // critic_ is V(s) or, with critic = noise-value, W(s, u)
    std::unique_ptr<torch::optim::Adam> actor_optimizer_, critic_optimizer_;
    std::unique_ptr<NoiseProcess> noise_;  // Markov (validate() checks): noise_->markov() != null
    Ar1Precisions precisions_;
    std::unique_ptr<ThreadPool> update_pool_;  // the actor's and the critic's halves of a step
};

}  // namespace acerac::algorithm
