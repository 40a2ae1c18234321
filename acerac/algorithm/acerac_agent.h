// ACERAC: Actor-Critic with Experience Replay and Autocorrelated aCtions (Szulc, Łyskawa,
// Wawrzyński, ICONIP 2020), as the paper's Section 4 defines it. Equation names refer to the
// labels of ../shared/reference/paper/acerac-framework-autocorrelated-actions.tex.
//
// Decisions (acerac-notes, top): row r of a minibatch holds window r (the authors' broadcast bug
// is not reproduced); the executed noise really is AR(1) per env; ξ is redrawn at every episode
// start, truncations included, and the first step of every episode uses Ω0 with μ = η = 0; the
// estimate ξ̂ = a_{i-1} − A(s_{i-1}; θ) is a constant; TD terms and density ratios are constants in
// both losses; truncations bootstrap V, terminations give V = 0.
#pragma once

#include <torch/arg.h>
#include <torch/optim/adam.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "acerac/algorithm/ar1_noise.h"
#include "acerac/algorithm/window_sampler.h"
#include "acerac/core/agent.h"
#include "acerac/core/mlp.h"
#include "acerac/core/replay.h"
#include "acerac/core/thread_pool.h"

namespace acerac {

// Hyperparameters; defaults are the paper's Table 1 (tab:ACERACParams) unless said otherwise.
// Per-env values (Hopper σ, Walker2D step-sizes) live in experiments/configs/acerac/<Env>.ini.
struct AceracOptions {
    TORCH_ARG(double, alpha) = 0.5;          // AR(1) noise autocorrelation α (Table 1: 0.5)
    TORCH_ARG(int64_t, tau) = 4;             // longest replayed action sequence τ (Table 1: 4)
    TORCH_ARG(double, b) = 2.0;              // soft truncation ψ_b(x) = b tanh(x/b) (Table 1: 2)
    TORCH_ARG(double, sigma) = 0.4;          // action noise std σ, C = σ²I (Table 1: 0.4)
    TORCH_ARG(double, actor_lr) = 3e-5;      // actor Adam step-size (Table 1: 3e-5)
    TORCH_ARG(double, critic_lr) = 6e-5;     // critic Adam step-size (Table 1: 6e-5)
    TORCH_ARG(int64_t, memory) = 1'000'000;  // replay capacity in transitions (Table 1: 1e6)
    TORCH_ARG(int64_t, batch_size) = 256;    // windows per minibatch (Table 1: 256)
    TORCH_ARG(int64_t, gradient_steps) = 1;  // gradient steps per env step (Table 1: 1)
    TORCH_ARG(int64_t, learning_starts) = 1000;  // env steps before learning (Table 1: 1e3)
    TORCH_ARG(double, gamma) = 0.99;             // discount γ (paper appendix: 0.99)
    TORCH_ARG(double, bound_penalty) = 1e-3;     // β of the bound penalty L (authors' code: 1e-3)
    TORCH_ARG(std::vector<int64_t>, hidden) = std::vector<int64_t>{256, 256};  // (authors: 256-256)
    TORCH_ARG(std::string, activation) = "tanh";  // hidden activation (authors: tanh)
    // Adam ε: 1e-7, the Keras default the authors ran with (torch's own default is 1e-8).
    TORCH_ARG(double, adam_eps) = 1e-7;
    // Rewards are multiplied by this before learning (not in the paper or the authors' code:
    // default 1, i.e. off). The critic then learns the scaled V.
    TORCH_ARG(double, reward_scale) = 1.0;

  public:  // TORCH_ARG leaves the section private
    template <typename F>
    void for_each_field(F&& f) {
        f("alpha", alpha_, "AR(1) noise autocorrelation alpha in [0, 1) (paper: 0.5)");
        f("tau", tau_, "longest replayed action sequence tau >= 1 (paper: 4)");
        f("b", b_, "soft truncation psi_b(x) = b tanh(x / b) of density ratios (paper: 2)");
        f("sigma", sigma_, "action noise standard deviation (paper: 0.4, Hopper 0.3)");
        f("actor_lr", actor_lr_, "actor Adam step-size (paper: 3e-5, Walker2D 5e-5)");
        f("critic_lr", critic_lr_, "critic Adam step-size (paper: 6e-5, Walker2D 1e-4)");
        f("memory", memory_, "replay buffer capacity in transitions (paper: 1e6)");
        f("batch_size", batch_size_, "windows per minibatch (paper: 256)");
        f("gradient_steps", gradient_steps_, "gradient steps per environment step (paper: 1)");
        f("learning_starts", learning_starts_, "environment steps before learning (paper: 1000)");
        f("gamma", gamma_, "discount factor (paper: 0.99)");
        f("bound_penalty", bound_penalty_, "coefficient of the squared-hinge bound penalty (1e-3)");
        f("hidden", hidden_, "hidden layer sizes of actor and critic (paper: 256,256)");
        f("activation", activation_, "hidden activation: tanh or relu (paper: tanh)");
        f("adam_eps", adam_eps_, "Adam epsilon (Keras default 1e-7, as the authors)");
        f("reward_scale", reward_scale_, "rewards are multiplied by this for learning (paper: 1)");
    }
    // Throws std::invalid_argument naming the flag (--alpha) and the bad value.
    void validate() const;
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
    torch::Tensor actor;    // scalar; its gradient is −Δθ of eq. (Actor:adj)
    torch::Tensor critic;   // scalar; its gradient is −Δν of eq. (Critic:adj)
    torch::Tensor td;       // [B, τ] detached: column n-1 is the n-step TD of eq. (gen:temp:diff)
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

AceracLosses combine_terms(const ActorTerms& actor, const CriticTerms& critic,
                           const WindowBatch& batch, const LossConstants& constants);

AceracLosses acerac_losses(Mlp& actor, Mlp& critic, const WindowBatch& batch,
                           const Ar1Precisions& precisions, const LossConstants& constants);

// ---- The agent ----

class AceracAgent : public Agent {
  public:
    AceracAgent(const AgentContext& context, const AceracOptions& options);

    torch::Tensor act(const torch::Tensor& obs, const torch::Tensor& episode_start,
                      ActMode mode) override;
    void observe(const StepBatch& batch) override;
    bool ready_to_update() const override;
    Metrics update() override;
    void save(torch::serialize::OutputArchive& archive) const override;
    void load(torch::serialize::InputArchive& archive) override;

    Mlp& actor() { return actor_; }
    Mlp& critic() { return critic_; }
    const ReplayStorage& replay() const { return replay_; }
    const Ar1Noise& noise() const { return noise_; }
    int64_t env_steps() const { return env_steps_; }
    int64_t gradient_steps_done() const { return gradient_steps_done_; }

  private:
    AceracOptions options_;
    int num_envs_;
    int64_t obs_dim_, act_dim_;
    Mlp actor_, critic_;
    std::unique_ptr<torch::optim::Adam> actor_optimizer_, critic_optimizer_;
    Ar1Noise noise_;
    ReplayStorage replay_;
    WindowSampler sampler_;
    Ar1Precisions precisions_;
    std::unique_ptr<ThreadPool> update_pool_;  // the actor's and the critic's halves of a step
    torch::Tensor last_mean_;  // A(s_t) of the last kExplore act(), stored by observe()
    bool has_last_mean_ = false;
    int64_t env_steps_ = 0, gradient_steps_done_ = 0;
};

}  // namespace acerac
