// ACERAC, top to bottom: options, networks, acting, sampling, losses, update, checkpoints.
// Equation numbers are the paper's printed ones (docs/acerac.md#equation-numbers).
#include "acerac/algorithm/acerac_agent.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "acerac/algorithm/noise_value_critic.h"
#include "acerac/core/agent/option_checks.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/base/memory_budget.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/noise/noise.h"

namespace acerac::algorithm {

// =================================== options ===================================

void AceracOptions::check() const {
    if (!is_markov_noise(noise_.noise())) {
        // docs/noise.md#acerac: the window densities condition on the previous sample only.
        option_checks::bad_flag(
            "noise", noise_.noise(),
            "must be white, ar1 or ou, a Markov process: ACERAC's exact window densities "
            "condition on the previous noise only, a pink/colored window depends on its whole "
            "FFT chunk");
    }
}

// =================================== networks ===================================
// Actor A(s; θ) (eq. 9) and critic V(s; ν), or W(s, u; ν) on the concatenation of s and the
// d-vector u: MLPs with normc(1.0) weights, zero biases, linear outputs, as the authors. No
// target networks, no learned std (σ is fixed).

namespace {

// The prefix precisions P_m, m = 1..τ, are two τ x τ x τ float64 tensors and each update's Gram
// matrices batch x τ x τ (docs/acerac.md#all-prefixes-at-once): τ³ grows fast, so the memory
// decides before they are built.
Ar1Precisions budgeted_precisions(const AceracOptions& options, double alpha) {
    const double window_length = static_cast<double>(options.window_length());
    const double batch = static_cast<double>(options.off_policy().batch_size());
    require_memory((2 * window_length + batch) * window_length * window_length * sizeof(double),
                   "--window-length " + std::to_string(options.window_length()) +
                       ": the prefix precisions and a minibatch's Gram matrices",
                   "(2 window_length + batch) x window_length^2 x 8 B");
    return ar1_prefix_precisions(options.window_length(), alpha);
}

Mlp make_mlp(int64_t in, int64_t out, const AceracOptions& options) {
    return Mlp(mlp_options(in, out, options.network()));
}

}  // namespace

AceracAgent::AceracAgent(const AgentContext& context, const AceracOptions& options)
    // A_t = A(s_t; θ) at acting time is stored with each transition
    // (docs/acerac.md#replay-windows), so the density of the executed actions under the behaviour
    // policy is known exactly.
    : OffPolicyAgent(context, option_checks::validated(options).off_policy(), options.gamma(),
                     {{"mean", {context.spec.act_dim}, torch::kFloat32}}),
      options_(options),
      actor_(make_mlp(obs_dim(), act_dim(), options_)),
      critic_(make_mlp(obs_dim() + (options_.noise_value_critic() ? act_dim() : 0), 1, options_)),
      // The exploration stream drives the noise (as the generator ACERAC always seeded from it).
      noise_(make_noise(options_.noise(), context, exploration_rng())),
      precisions_(budgeted_precisions(options_, noise_->markov()->alpha())),
      update_pool_(std::make_unique<ThreadPool>(std::min(context.update_threads, 2))) {
    // Two separate Adam optimisers (β 0.9, 0.999, no weight decay), as the authors.
    actor_optimizer_ = std::make_unique<torch::optim::Adam>(
        actor_->parameters(),
        torch::optim::AdamOptions(options_.actor_lr()).eps(options_.adam_eps()));
    critic_optimizer_ = std::make_unique<torch::optim::Adam>(
        critic_->parameters(),
        torch::optim::AdamOptions(options_.critic_lr()).eps(options_.adam_eps()));
    // The precisions are float64 for exactness; the update runs in float32.
    precisions_.p0 = precisions_.p0.to(torch::kFloat32);
    precisions_.p1 = precisions_.p1.to(torch::kFloat32);
}

LossConstants AceracAgent::loss_constants() const {
    // α is the process's per-step correlation: noise_alpha (ar1), 0 (white), exp(−θ·dt) (ou).
    return LossConstants{noise().alpha(), noise().sigma(),          options_.gamma(),
                         options_.b(),    options_.bound_penalty(), options_.reward_scale()};
}

// =================================== acting ===================================

torch::Tensor AceracAgent::select_action(const torch::Tensor& obs,
                                         const torch::Tensor& episode_start, ActMode mode) {
    torch::NoGradGuard no_grad;
    torch::Tensor mean = actor_->forward(obs.to(torch::kFloat32));
    // Evaluation sends the unclipped mean and leaves the noise state alone.
    if (mode == ActMode::kDeterministic) return mean;
    if (obs.size(0) != num_envs()) {
        throw std::invalid_argument("act(kExplore): expected " + std::to_string(num_envs()) +
                                    " observations (one per training env), got " +
                                    std::to_string(obs.size(0)));
    }
    // eq. (9): a_t = A(s_t; θ) + ξ_t, ξ from eq. (4) per env. The env clips; the
    // replay keeps the unclipped a_t so the densities below are exact.
    remember("mean", mean);
    return mean + noise_->sample(episode_start);
}

// =================================== sampling ===================================
// docs/acerac.md#replay-windows (the paper's Sec. 4.1, points 1-3): uniform i, the window
// s_i..s_{i+L-1} (WindowSampler), the predecessor.

WindowBatch gather_window_batch(const ReplayStorage& storage, const Windows& windows) {
    auto window = [&](const char* name) { return WindowSampler::gather(storage, name, windows); };
    auto prev = [&](const char* name) {
        return WindowSampler::gather_prev(storage, name, windows);
    };
    WindowBatch w;
    w.obs = window("obs");
    w.action = window("action");
    w.mean = window("mean");
    w.reward = window("reward");
    w.next_obs = window("next_obs");
    w.terminated = window("terminated").to(torch::kFloat32);
    w.valid = windows.valid.to(torch::kFloat32);
    w.has_prev = windows.has_prev.to(torch::kFloat32);
    w.prev_obs = prev("obs");
    w.prev_action = prev("action");
    w.prev_mean = prev("mean");
    return w;
}

// =================================== losses ===================================

// The actor's half: every term that depends on θ (docs/acerac.md#window-densities, #bound-penalty).
ActorTerms actor_terms(Mlp& actor, const WindowBatch& w, const Ar1Precisions& precisions,
                       const LossConstants& c) {
    const int64_t batch = w.obs.size(0), window_length = w.obs.size(1), d = w.action.size(2);
    const auto steps = torch::arange(1, window_length + 1, w.obs.options());
    const auto alpha_pow = torch::pow(c.alpha, steps).view({1, window_length, 1});  // α^{k+1}
    const auto valid = w.valid;
    const auto valid_steps = valid.unsqueeze(2);
    const auto has_prev = w.has_prev.unsqueeze(1);

    // Point 2: the previous noise, conditioning the window when s_{i-1} is in the same episode.
    // Acting time: ξ_{i-1} = a_{i-1} − A_{i-1}; now: a_{i-1} − A(s_{i-1}; θ), a constant in θ.
    // Without a predecessor μ = η = 0 (has_prev = 0 zeroes them) and Ω2 = Ω0.
    torch::Tensor xi_prev_now;
    {
        torch::NoGradGuard no_grad;
        xi_prev_now = (w.prev_action - actor->forward(w.prev_obs)) * has_prev;
    }
    const auto xi_prev_then = (w.prev_action - w.prev_mean) * has_prev;

    // Point 3: η_{i+k} = α^{k+1} ξ̂_{i-1} (docs/acerac.md#window-matrices), the centred action
    // sequences
    //   x_now  = ā − Ā(s̄; θ) − η̄,   x_then = ā − Ā − μ̄,   zero past the window's end.
    ActorTerms t;
    t.mean_now = actor->forward(w.obs.reshape({batch * window_length, -1}))
                     .reshape({batch, window_length, d});
    const auto x_now = (w.action - t.mean_now - alpha_pow * xi_prev_now.unsqueeze(1)) * valid_steps;
    const auto x_then = (w.action - w.mean - alpha_pow * xi_prev_then.unsqueeze(1)) * valid_steps;

    // ln φ(ā; Ā(θ)+η̄, Ω2ⁿ) for every prefix n, up to the constant that cancels everywhere (σ is
    // fixed): −½ xᵀ(Ω2ⁿ)⁻¹x with the closed-form block-tridiagonal precisions.
    t.log_phi_now = -0.5 * ar1_prefix_quadratic_forms(x_now, w.has_prev, precisions, c.sigma);
    {
        torch::NoGradGuard no_grad;
        t.log_phi_then = -0.5 * ar1_prefix_quadratic_forms(x_then, w.has_prev, precisions, c.sigma);
    }

    // Bound penalty L(s, θ): squared hinge of A outside [-1, 1] (the VecEnv's normalised box),
    // summed over dimensions, averaged over the window's valid steps, times β.
    const auto outside = torch::relu(t.mean_now.abs() - 1.0);
    t.penalty = c.bound_penalty * ((outside.square().sum(2) * valid).sum(1) / valid.sum(1)).mean();
    return t;
}

// The critic's half: V(s_i; ν) and the bootstrap values V(s_{i+n}).
CriticTerms critic_terms(Mlp& critic, const WindowBatch& w) {
    const int64_t batch = w.obs.size(0), window_length = w.obs.size(1);
    CriticTerms t;
    t.value_start = critic->forward(w.obs.select(1, 0)).squeeze(1);  // V(s_i; ν)
    torch::NoGradGuard no_grad;
    // V(s_{i+n}) = 0 when s_{i+n} is terminal; a truncated window bootstraps its true final obs.
    t.value_next = critic->forward(w.next_obs.reshape({batch * window_length, -1}))
                       .reshape({batch, window_length});
    t.value_next = t.value_next * (1.0 - w.terminated);
    return t;
}

torch::Tensor soft_truncated_ratios(const ActorTerms& a, double b) {
    // ψ_b(x) = b tanh(x/b). exp overflow to +inf is harmless: tanh(inf) = 1 gives b.
    return b * torch::tanh(torch::exp(a.log_phi_now.detach() - a.log_phi_then) / b);
}

torch::Tensor discounted_returns(const WindowBatch& w, const LossConstants& c) {
    const int64_t window_length = w.obs.size(1);
    const auto gamma_pow =
        torch::pow(c.gamma, torch::arange(window_length, w.obs.options()));  // γ^k
    return torch::cumsum(w.reward * (w.valid * c.reward_scale) * gamma_pow, 1);
}

AceracLosses combine_terms(const ActorTerms& a, const CriticTerms& v, const WindowBatch& w,
                           const LossConstants& c) {
    const int64_t window_length = w.obs.size(1);
    const auto gamma_pow =
        torch::pow(c.gamma, torch::arange(window_length + 1, w.obs.options()));  // γ^k
    const auto valid = w.valid;
    const auto length = valid.sum(1);  // L

    // eq. (13), second factor: ψ_b(φ_now/φ_then).
    const auto psi = soft_truncated_ratios(a, c.b);

    // eq. (13), first factor: r_i + … + γ^{n-1} r_{i+n-1} + γⁿ V(s_{i+n}) − V(s_i).
    const auto returns = discounted_returns(w, c);
    const auto td =
        returns + gamma_pow.slice(0, 1) * v.value_next - v.value_start.detach().unsqueeze(1);

    // dⁿ_i = TD·ψ for n ≤ L. `where`, not a product, so padding can never leak a NaN or inf in.
    const auto dn = torch::where(valid > 0, td * psi, torch::zeros_like(td));
    // The paper's 1/τ over n = 1..τ is 1/L over the prefixes the window really has
    // (docs/acerac.md#mean-over-valid-prefixes).
    const auto dn_mean = dn / length.unsqueeze(1);

    AceracLosses out;
    // eq. (14): Δθ = (1/L) Σ_n ∇θ ln φ(ā; Ā(θ)+η̄, Ω2ⁿ) dⁿ − ∇θ L; the loss is −Δθ's
    // potential.
    out.actor = -(dn_mean * a.log_phi_now).sum(1).mean() + a.penalty;
    // eq. (15): Δν = (1/L) Σ_n ∇ν V(s_i; ν) dⁿ (a semi-gradient: dⁿ is a constant).
    out.critic = -(v.value_start * dn_mean.sum(1)).mean();
    out.td = td;
    out.psi = psi;
    out.d = dn;
    out.penalty = a.penalty.detach();
    out.log_ratio = (a.log_phi_now.detach() - a.log_phi_then) * valid;
    out.value = v.value_start.detach();
    out.mean_now = a.mean_now.detach();
    return out;
}

AceracLosses acerac_losses(Mlp& actor, Mlp& critic, const WindowBatch& w,
                           const Ar1Precisions& precisions, const LossConstants& c) {
    return combine_terms(actor_terms(actor, w, precisions, c), critic_terms(critic, w), w, c);
}

// =================================== update ===================================

namespace {

// The metrics both critics report alike: window shape, the actor's means against the action box,
// and the gradient norms.
void add_window_metrics(TensorMetrics& m, const WindowBatch& batch, const torch::Tensor& mean_now,
                        const torch::Tensor& actor_grad, const torch::Tensor& critic_grad) {
    const auto valid = batch.valid;
    const auto n_valid = valid.sum();
    m.add("train/window_length", valid.sum(1).mean());
    m.add("train/has_prev", batch.has_prev.mean());
    m.add("train/actor_mean_abs", (mean_now.abs().mean(2) * valid).sum() / n_valid);
    m.add("train/actor_out_of_bounds",
          ((mean_now.abs() > 1.0).to(valid.scalar_type()).mean(2) * valid).sum() / n_valid);
    m.add("grad/actor_norm", actor_grad);
    m.add("grad/critic_norm", critic_grad);
}

}  // namespace

Metrics AceracAgent::gradient_step() {
    const LossConstants constants = loss_constants();
    Windows windows = WindowSampler::sample(replay(), off_policy_options().batch_size(),
                                            options_.window_length(), sampling_rng());
    WindowBatch batch = gather_window_batch(replay(), windows);
    if (options_.noise_value_critic()) return noise_value_gradient_step(batch, constants);
    // The actor's and the critic's halves share no parameters and meet only in the constants
    // TD and ψ, so each half runs forward, then backward and Adam, on its own thread (with one
    // update thread, both run here in turn; the numbers are the same).
    ActorTerms actor_half;
    CriticTerms critic_half;
    update_pool_->in_parallel(
        [&] { actor_half = actor_terms(actor_, batch, precisions_, constants); },
        [&] { critic_half = critic_terms(critic_, batch); });
    AceracLosses losses = combine_terms(actor_half, critic_half, batch, constants);
    torch::Tensor actor_grad, critic_grad;
    update_pool_->in_parallel(
        [&] {
            actor_optimizer_->zero_grad();
            losses.actor.backward();
            actor_grad = gradient_norm(actor_->parameters());
            actor_optimizer_->step();
        },
        [&] {
            critic_optimizer_->zero_grad();
            losses.critic.backward();
            critic_grad = gradient_norm(critic_->parameters());
            critic_optimizer_->step();
        });

    // Metrics over the valid prefixes only, read with one synchronisation.
    torch::NoGradGuard no_grad;
    const auto valid = batch.valid;
    const auto n_valid = valid.sum();
    const auto td = torch::where(valid > 0, losses.td, torch::zeros_like(losses.td));
    const auto td_mean = td.sum() / n_valid;
    const auto target = (losses.td + losses.value.unsqueeze(1)) * valid;
    const auto fraction = [&](const torch::Tensor& mask) {
        return (mask.to(valid.scalar_type()) * valid).sum() / n_valid;
    };
    TensorMetrics m;
    m.add("loss/actor", losses.actor);
    m.add("loss/critic", losses.critic);
    m.add("loss/bound_penalty", losses.penalty);
    m.add("train/td_mean", td_mean);
    m.add("train/td_abs_mean", td.abs().sum() / n_valid);
    m.add("train/td_std", (td.square().sum() / n_valid - td_mean.square()).clamp_min(0).sqrt());
    m.add("train/value_mean", losses.value.mean());
    m.add("train/target_mean", target.sum() / n_valid);
    m.add("train/psi_mean", (losses.psi * valid).sum() / n_valid);
    m.add("train/psi_saturated", fraction(losses.psi > 0.99 * options_.b()));
    m.add("train/log_ratio_mean", losses.log_ratio.sum() / n_valid);
    m.add("train/log_ratio_abs_mean", losses.log_ratio.abs().sum() / n_valid);
    add_window_metrics(m, batch, losses.mean_now, actor_grad, critic_grad);
    return m.read();
}

// The later variant's step (docs/acerac.md#the-noise-value-critic-variant). Its actor loss reads
// the critic (the bootstrap term W(s_{i+L}, u_{i+L}(θ))), so the halves meet in one more place: the
// actor's backward pass runs through the critic's weights. Both halves therefore finish their
// backward passes before either optimiser steps, and the actor's pass accumulates gradients into
// the actor's parameters only.
Metrics AceracAgent::noise_value_gradient_step(const WindowBatch& batch,
                                               const LossConstants& constants) {
    ActorTerms actor_half;
    NoiseValueBootstrap bootstrap;
    NoiseValueCriticTerms critic_half;
    update_pool_->in_parallel(
        [&] {
            actor_half = actor_terms(actor_, batch, precisions_, constants);
            bootstrap = noise_value_bootstrap(actor_, critic_, actor_half, batch, constants.alpha);
        },
        [&] { critic_half = noise_value_critic_terms(actor_, critic_, batch, constants.alpha); });
    NoiseValueLosses losses =
        combine_noise_value_terms(actor_half, bootstrap, critic_half, batch, constants);
    torch::Tensor actor_grad, critic_grad;
    const auto actor_params = actor_->parameters();
    update_pool_->in_parallel(
        [&] {
            actor_optimizer_->zero_grad();
            losses.actor.backward({}, c10::nullopt, false, at::TensorList(actor_params));
            actor_grad = gradient_norm(actor_params);
        },
        [&] {
            critic_optimizer_->zero_grad();
            losses.critic.backward();
            critic_grad = gradient_norm(critic_->parameters());
        });
    update_pool_->in_parallel([&] { actor_optimizer_->step(); },
                              [&] { critic_optimizer_->step(); });

    // Metrics of the one full-window term per window, read with one synchronisation.
    torch::NoGradGuard no_grad;
    const auto valid = batch.valid;
    const auto td = losses.td;
    const auto td_mean = td.mean();
    TensorMetrics m;
    m.add("loss/actor", losses.actor);
    m.add("loss/critic", losses.critic);
    m.add("loss/bound_penalty", losses.penalty);
    m.add("loss/actor_bootstrap", losses.bootstrap);
    m.add("train/td_mean", td_mean);
    m.add("train/td_abs_mean", td.abs().mean());
    m.add("train/td_std", (td.square().mean() - td_mean.square()).clamp_min(0).sqrt());
    m.add("train/value_mean", losses.value.mean());
    m.add("train/target_mean", (td + losses.value).mean());
    m.add("train/psi_mean", losses.psi.mean());
    m.add("train/psi_saturated", (losses.psi > 0.99 * options_.b()).to(valid.scalar_type()).mean());
    m.add("train/log_ratio_mean", losses.log_ratio.mean());
    m.add("train/log_ratio_abs_mean", losses.log_ratio.abs().mean());
    add_window_metrics(m, batch, losses.mean_now, actor_grad, critic_grad);
    return m.read();
}

// =================================== checkpoints ===================================

void AceracAgent::learner_state(StateArchive& state) {
    state.module("actor", *actor_);
    state.module("critic", *critic_);
    state.optimizer("optimizer/actor", *actor_optimizer_);
    state.optimizer("optimizer/critic", *critic_optimizer_);
    state.part("noise/", *noise_);
}

ACERAC_REGISTER_AGENT("acerac", AceracAgent, AceracOptions,
                      "Actor-Critic with Experience Replay and Autocorrelated aCtions");

}  // namespace acerac::algorithm
