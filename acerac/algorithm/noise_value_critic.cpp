// The noise-value critic variant of ACERAC, top to bottom: the critic's input, the bootstrap, the
// losses (docs/acerac.md#the-noise-value-critic-variant). The update that runs them is
// AceracAgent::noise_value_gradient_step (acerac_agent.cpp).
#include "acerac/algorithm/noise_value_critic.h"

#include <torch/torch.h>

namespace acerac::algorithm {

namespace {

// x[b, L_b − 1]: the value at each window's last valid step, for x of shape [B, τ] or [B, τ, n].
torch::Tensor at_last_step(const torch::Tensor& x, const torch::Tensor& valid) {
    auto last = (valid.sum(1) - 1).to(torch::kLong).unsqueeze(1);  // [B, 1]
    if (x.dim() == 2) return x.gather(1, last).squeeze(1);
    last = last.unsqueeze(2).expand({x.size(0), 1, x.size(2)});
    return x.gather(1, last).squeeze(1);
}

torch::Tensor noise_value(Mlp& critic, const torch::Tensor& obs, const torch::Tensor& u) {
    return critic->forward(torch::cat({obs, u}, 1)).squeeze(1);
}

}  // namespace

// =================================== the critic's input ===================================

NoiseValueCriticTerms noise_value_critic_terms(Mlp& actor, Mlp& critic, const WindowBatch& w,
                                               double alpha) {
    NoiseValueCriticTerms t;
    const auto obs_start = w.obs.select(1, 0);
    {
        // u is the critic's input, not a parameter path: the critic's loss moves ν only.
        torch::NoGradGuard no_grad;
        const auto xi_prev = w.prev_action - actor->forward(w.prev_obs);  // ξ̂_{i-1}
        const auto conditional_mean = actor->forward(obs_start) + alpha * xi_prev;
        // `where`, so a missing predecessor's padding cannot leak in.
        t.input_start =
            torch::where(w.has_prev.unsqueeze(1) > 0, conditional_mean, w.action.select(1, 0));
    }
    t.value_start = noise_value(critic, obs_start, t.input_start);
    return t;
}

// =================================== the bootstrap ===================================

NoiseValueBootstrap noise_value_bootstrap(Mlp& actor, Mlp& critic, const ActorTerms& a,
                                          const WindowBatch& w, double alpha) {
    NoiseValueBootstrap t;
    t.next_obs = at_last_step(w.next_obs, w.valid);
    t.terminated = at_last_step(w.terminated, w.valid);
    // The noise of the window's last step under the current actor, ξ̂_{i+L-1}, continues into
    // s_{i+L}: u_{i+L} is the mean of a_{i+L} given it. Both means carry θ's gradient.
    const auto xi_last = at_last_step(w.action, w.valid) - at_last_step(a.mean_now, w.valid);
    t.input_next = actor->forward(t.next_obs) + alpha * xi_last;
    // W = 0 after a terminal state; a truncation bootstraps with its true final observation.
    t.value_next = noise_value(critic, t.next_obs, t.input_next) * (1.0 - t.terminated);
    return t;
}

// =================================== losses ===================================

NoiseValueLosses combine_noise_value_terms(const ActorTerms& a, const NoiseValueBootstrap& boot,
                                           const NoiseValueCriticTerms& v, const WindowBatch& w,
                                           const LossConstants& c) {
    const auto length = w.valid.sum(1);  // L
    auto full_window = [&](const torch::Tensor& x) { return at_last_step(x, w.valid); };
    const auto gamma_length = torch::pow(c.gamma, length);  // γ^L

    // ψ_b of the density ratio of the whole window (its own L-step precision).
    const auto psi = full_window(soft_truncated_ratios(a, c.b));
    // One TD term for the whole window: Σ_{k<L} γ^k c r_{i+k} + γ^L W(s_{i+L}, u_{i+L}) − W(s_i,
    // u_i).
    const auto td = full_window(discounted_returns(w, c)) +
                    gamma_length * boot.value_next.detach() - v.value_start.detach();
    const auto d = td * psi;
    const auto d_scaled = d / length;  // the 1/L the authors kept from the mean over prefixes
    // The actor's term through the critic: γ^L W(s_{i+L}, u_{i+L}(θ)) ψ, ψ a constant.
    const auto bootstrap = (gamma_length * boot.value_next * psi).mean();

    NoiseValueLosses out;
    // Δθ = (d/L) ∇θ ln φ(ā; Ā(θ) + η̄, Ω2^L) + ∇θ γ^L W(s_{i+L}, u_{i+L}(θ)) ψ − ∇θ L(s, θ).
    out.actor = -(d_scaled * full_window(a.log_phi_now)).mean() - bootstrap + a.penalty;
    // Δν = (d/L) ∇ν W(s_i, u_i; ν), a semi-gradient.
    out.critic = -(v.value_start * d_scaled).mean();
    out.td = td;
    out.psi = psi;
    out.d = d;
    out.penalty = a.penalty.detach();
    out.bootstrap = bootstrap.detach();
    out.log_ratio = full_window(a.log_phi_now.detach() - a.log_phi_then);
    out.value = v.value_start.detach();
    out.mean_now = a.mean_now.detach();
    return out;
}

NoiseValueLosses noise_value_losses(Mlp& actor, Mlp& critic, const WindowBatch& w,
                                    const Ar1Precisions& precisions, const LossConstants& c) {
    const ActorTerms a = actor_terms(actor, w, precisions, c);
    const NoiseValueBootstrap boot = noise_value_bootstrap(actor, critic, a, w, c.alpha);
    return combine_noise_value_terms(a, boot, noise_value_critic_terms(actor, critic, w, c.alpha),
                                     w, c);
}

}  // namespace acerac::algorithm
