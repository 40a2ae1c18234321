// ACERAC's later variant (Łyskawa and Wawrzyński, "ACERAC: Efficient reinforcement learning in
// fine time discretization", IEEE TNNLS): the noise-value critic W(s, u) and the losses of its
// one full-window TD term, selected with `critic = noise-value`. The maths and every deviation
// from the authors' code are in docs/acerac.md#the-noise-value-critic-variant.
//
// Shared with the paper's variant (acerac_agent.h): the window batch, the window densities and
// the bound penalty (actor_terms), ψ_b (soft_truncated_ratios) and the discounted rewards
// (discounted_returns). What differs is here: the critic's input u, the bootstrap through
// W(s_{i+L}, u_{i+L}(θ)), and the single term for the whole window of L steps.
#pragma once

#include <torch/types.h>

#include "acerac/algorithm/acerac_agent.h"
#include "acerac/core/agent/mlp.h"

namespace acerac::algorithm {

// The critic's half: W at the window's first state.
struct NoiseValueCriticTerms {
    // [B, d] u_i, a constant: the mean of a_i given the previous noise, A(s_i; θ) + α ξ̂_{i-1}
    // with ξ̂_{i-1} = a_{i-1} − A(s_{i-1}; θ); at an episode start a_i itself (as the authors).
    torch::Tensor input_start;
    torch::Tensor value_start;  // [B] W(s_i, u_i; ν), differentiable in ν
};
NoiseValueCriticTerms noise_value_critic_terms(Mlp& actor, Mlp& critic, const WindowBatch& batch,
                                               double alpha);

// The bootstrap after the window's last valid step i+L-1, computed on the actor's side because
// the actor's loss differentiates it through u.
struct NoiseValueBootstrap {
    torch::Tensor next_obs;    // [B, obs_dim] s_{i+L} (the true final obs at an episode end)
    torch::Tensor terminated;  // [B] 1 where s_{i+L} is terminal
    // [B, d] u_{i+L} = A(s_{i+L}; θ) + α (a_{i+L-1} − A(s_{i+L-1}; θ)), differentiable in θ
    torch::Tensor input_next;
    // [B] W(s_{i+L}, u_{i+L}; ν), 0 where s_{i+L} is terminal; differentiable in θ through u
    // (the actor's loss takes only the actor's gradient of it)
    torch::Tensor value_next;
};
NoiseValueBootstrap noise_value_bootstrap(Mlp& actor, Mlp& critic, const ActorTerms& actor_terms,
                                          const WindowBatch& batch, double alpha);

struct NoiseValueLosses {
    torch::Tensor actor;      // scalar; its gradient is −Δθ
    torch::Tensor critic;     // scalar; its gradient is −Δν
    torch::Tensor td;         // [B] detached: the full-window TD
    torch::Tensor psi;        // [B] detached: ψ_b of the full window's density ratio
    torch::Tensor d;          // [B] detached: TD·ψ
    torch::Tensor penalty;    // scalar, detached: the bound penalty's share of the actor loss
    torch::Tensor bootstrap;  // scalar, detached: mean γ^L W(s_{i+L}, u_{i+L}) ψ, the actor's term
    // Diagnostics, all detached.
    torch::Tensor log_ratio;  // [B] ln(φ_now/φ_then) of the full window
    torch::Tensor value;      // [B] W(s_i, u_i; ν)
    torch::Tensor mean_now;   // [B, τ, d] A(s_{i+k}; θ)
};

NoiseValueLosses combine_noise_value_terms(const ActorTerms& actor,
                                           const NoiseValueBootstrap& bootstrap,
                                           const NoiseValueCriticTerms& critic,
                                           const WindowBatch& batch,
                                           const LossConstants& constants);

NoiseValueLosses noise_value_losses(Mlp& actor, Mlp& critic, const WindowBatch& batch,
                                    const Ar1Precisions& precisions,
                                    const LossConstants& constants);

}  // namespace acerac::algorithm
