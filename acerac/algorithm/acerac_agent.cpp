// ACERAC, top to bottom: options, networks, acting, sampling, losses, update, checkpoints.
// Equation labels are those of the paper's LaTeX source (Sections 3-4).
#include "acerac/algorithm/acerac_agent.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "acerac/core/archive.h"
#include "acerac/core/strings.h"

namespace acerac {

// =================================== options ===================================

namespace {

[[noreturn]] void bad_option(const char* field, const std::string& value, const char* rule) {
    throw std::invalid_argument("--" + kebab(field) + " must be " + rule + " (got " + value + ")");
}

void require(bool ok, const char* field, double value, const char* rule) {
    if (!ok) bad_option(field, format_double(value), rule);
}

void require(bool ok, const char* field, int64_t value, const char* rule) {
    if (!ok) bad_option(field, std::to_string(value), rule);
}

}  // namespace

void AceracOptions::validate() const {
    // Written as !(ok) tests so NaN fails every range check.
    require(alpha_ >= 0.0 && alpha_ < 1.0, "alpha", alpha_, "in [0, 1)");
    require(tau_ >= 1, "tau", tau_, ">= 1");
    require(b_ > 0.0 && std::isfinite(b_), "b", b_, "> 0 and finite");
    require(sigma_ > 0.0 && std::isfinite(sigma_), "sigma", sigma_, "> 0 and finite");
    require(actor_lr_ > 0.0 && std::isfinite(actor_lr_), "actor_lr", actor_lr_, "> 0");
    require(critic_lr_ > 0.0 && std::isfinite(critic_lr_), "critic_lr", critic_lr_, "> 0");
    require(memory_ >= 1, "memory", memory_, ">= 1");
    require(batch_size_ >= 1, "batch_size", batch_size_, ">= 1");
    require(gradient_steps_ >= 1, "gradient_steps", gradient_steps_, ">= 1");
    require(learning_starts_ >= 0, "learning_starts", learning_starts_, ">= 0");
    require(gamma_ >= 0.0 && gamma_ <= 1.0, "gamma", gamma_, "in [0, 1]");
    require(bound_penalty_ >= 0.0 && std::isfinite(bound_penalty_), "bound_penalty", bound_penalty_,
            ">= 0");
    require(adam_eps_ > 0.0 && std::isfinite(adam_eps_), "adam_eps", adam_eps_, "> 0");
    require(reward_scale_ > 0.0 && std::isfinite(reward_scale_), "reward_scale", reward_scale_,
            "> 0 and finite");
    if (hidden_.empty()) bad_option("hidden", "an empty list", "a non-empty list of sizes >= 1");
    for (int64_t h : hidden_) require(h >= 1, "hidden", h, "a list of sizes >= 1");
    if (activation_ != "tanh" && activation_ != "relu") {
        bad_option("activation", "'" + activation_ + "'", "tanh or relu");
    }
}

// =================================== networks ===================================
// Actor A(s; θ) (eq. ctrl=A+xi) and critic V(s; ν): MLPs with normc(1.0) weights, zero biases,
// linear outputs, as the authors. No target networks, no learned std (σ is fixed).

namespace {

Mlp make_mlp(int64_t in, int64_t out, const AceracOptions& options) {
    MlpOptions m;
    m.in = in;
    m.out = out;
    m.hidden = options.hidden();
    m.activation = parse_activation(options.activation());
    return Mlp(m);
}

std::vector<ReplayField> replay_fields(int64_t obs_dim, int64_t act_dim) {
    return {{"obs", {obs_dim}, torch::kFloat32},
            {"action", {act_dim}, torch::kFloat32},  // a_t as executed, unclipped
            {"mean", {act_dim}, torch::kFloat32},    // A_t = A(s_t; θ) at acting time
            {"reward", {}, torch::kFloat32},
            {"next_obs", {obs_dim}, torch::kFloat32},
            {"terminated", {}, torch::kBool},
            {"truncated", {}, torch::kBool},
            {"episode_start", {}, torch::kBool}};
}

AceracOptions validated(const AceracOptions& options, const AgentContext& context) {
    options.validate();
    if (options.memory() < context.num_envs) {
        throw std::invalid_argument("--memory must be >= the number of envs " +
                                    std::to_string(context.num_envs) + " (got " +
                                    std::to_string(options.memory()) + ")");
    }
    return options;
}

// Independent streams for noise and sampling, both derived from the one agent seed.
constexpr uint64_t kNoiseStream = 0x9E3779B97F4A7C15ULL;
constexpr uint64_t kSamplerStream = 0xD1B54A32D192ED03ULL;

}  // namespace

AceracAgent::AceracAgent(const AgentContext& context, const AceracOptions& options)
    : options_(validated(options, context)),
      num_envs_(context.num_envs),
      obs_dim_(context.spec.obs_dim),
      act_dim_(context.spec.act_dim),
      actor_(make_mlp(obs_dim_, act_dim_, options_)),
      critic_(make_mlp(obs_dim_, 1, options_)),
      noise_(num_envs_, act_dim_, options_.alpha(), options_.sigma(), context.seed ^ kNoiseStream),
      // The ring holds --memory transitions in total, spread over the env columns.
      replay_(options_.memory() / num_envs_, num_envs_, replay_fields(obs_dim_, act_dim_)),
      sampler_(options_.tau(), context.seed ^ kSamplerStream),
      precisions_(ar1_prefix_precisions(options_.tau(), options_.alpha())),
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

// =================================== acting ===================================

torch::Tensor AceracAgent::act(const torch::Tensor& obs, const torch::Tensor& episode_start,
                               ActMode mode) {
    torch::NoGradGuard no_grad;
    torch::Tensor mean = actor_->forward(obs.to(torch::kFloat32));
    // Evaluation sends the unclipped mean and leaves the noise state alone.
    if (mode == ActMode::kDeterministic) return mean;
    if (obs.size(0) != num_envs_) {
        throw std::invalid_argument("act(kExplore): expected " + std::to_string(num_envs_) +
                                    " observations (one per training env), got " +
                                    std::to_string(obs.size(0)));
    }
    // eq. (ctrl=A+xi): a_t = A(s_t; θ) + ξ_t, ξ from eq. (AR:xi) per env. The env clips; the
    // replay keeps the unclipped a_t so the densities below are exact.
    last_mean_ = mean;
    has_last_mean_ = true;
    return mean + noise_.step(episode_start);
}

void AceracAgent::observe(const StepBatch& batch) {
    if (!has_last_mean_) throw std::logic_error("ACERAC observe() without a kExplore act()");
    // Sec. 4: the tuple ⟨s_t, A_t, a_t, r_t, s_{t+1}⟩ plus the episode flags the sampler needs.
    replay_.add({{"obs", batch.obs},
                 {"action", batch.action},
                 {"mean", last_mean_},
                 {"reward", batch.reward},
                 {"next_obs", batch.next_obs},
                 {"terminated", batch.terminated},
                 {"truncated", batch.truncated},
                 {"episode_start", batch.episode_start}});
    has_last_mean_ = false;
    env_steps_ += num_envs_;
}

bool AceracAgent::ready_to_update() const { return env_steps_ > options_.learning_starts(); }

// =================================== sampling ===================================
// Sec. 4.1 points 1-3: uniform i, the window s_i..s_{i+L-1} (WindowSampler), the predecessor.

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

// The actor's half: every term that depends on θ (Sec. 4.1 points 2-3 and the penalty L).
ActorTerms actor_terms(Mlp& actor, const WindowBatch& w, const Ar1Precisions& precisions,
                       const LossConstants& c) {
    const int64_t batch = w.obs.size(0), tau = w.obs.size(1), d = w.action.size(2);
    const auto steps = torch::arange(1, tau + 1, w.obs.options());
    const auto alpha_pow = torch::pow(c.alpha, steps).view({1, tau, 1});  // α^{k+1}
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

    // Point 3: η_{i+k} = α^{k+1} ξ̂_{i-1} (eq. mu^k), the centred action sequences
    //   x_now  = ā − Ā(s̄; θ) − η̄,   x_then = ā − Ā − μ̄,   zero past the window's end.
    ActorTerms t;
    t.mean_now = actor->forward(w.obs.reshape({batch * tau, -1})).reshape({batch, tau, d});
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
    const int64_t batch = w.obs.size(0), tau = w.obs.size(1);
    CriticTerms t;
    t.value_start = critic->forward(w.obs.select(1, 0)).squeeze(1);  // V(s_i; ν)
    torch::NoGradGuard no_grad;
    // V(s_{i+n}) = 0 when s_{i+n} is terminal; a truncated window bootstraps its true final obs.
    t.value_next = critic->forward(w.next_obs.reshape({batch * tau, -1})).reshape({batch, tau});
    t.value_next = t.value_next * (1.0 - w.terminated);
    return t;
}

AceracLosses combine_terms(const ActorTerms& a, const CriticTerms& v, const WindowBatch& w,
                           const LossConstants& c) {
    const int64_t tau = w.obs.size(1);
    const auto gamma_pow = torch::pow(c.gamma, torch::arange(tau + 1, w.obs.options()));  // γ^k
    const auto valid = w.valid;
    const auto length = valid.sum(1);  // L

    // eq. (gen:temp:diff), second factor: ψ_b(φ_now/φ_then), ψ_b(x) = b tanh(x/b). exp overflow
    // to +inf is harmless: tanh(inf) = 1 gives b.
    const auto psi = c.b * torch::tanh(torch::exp(a.log_phi_now.detach() - a.log_phi_then) / c.b);

    // eq. (gen:temp:diff), first factor: r_i + … + γ^{n-1} r_{i+n-1} + γⁿ V(s_{i+n}) − V(s_i).
    const auto returns =
        torch::cumsum(w.reward * (valid * c.reward_scale) * gamma_pow.slice(0, 0, tau), 1);
    const auto td =
        returns + gamma_pow.slice(0, 1) * v.value_next - v.value_start.detach().unsqueeze(1);

    // dⁿ_i = TD·ψ for n ≤ L. `where`, not a product, so padding can never leak a NaN or inf in.
    const auto dn = torch::where(valid > 0, td * psi, torch::zeros_like(td));
    // The paper's 1/τ over n = 1..τ is 1/L over the prefixes the window really has (notes §4).
    const auto dn_mean = dn / length.unsqueeze(1);

    AceracLosses out;
    // eq. (Actor:adj): Δθ = (1/L) Σ_n ∇θ ln φ(ā; Ā(θ)+η̄, Ω2ⁿ) dⁿ − ∇θ L; the loss is −Δθ's
    // potential.
    out.actor = -(dn_mean * a.log_phi_now).sum(1).mean() + a.penalty;
    // eq. (Critic:adj): Δν = (1/L) Σ_n ∇ν V(s_i; ν) dⁿ (a semi-gradient: dⁿ is a constant).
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

double grad_norm(const std::vector<torch::Tensor>& params) {
    double sq = 0;
    for (const auto& p : params) {
        if (p.grad().defined()) sq += p.grad().pow(2).sum().item<double>();
    }
    return std::sqrt(sq);
}

}  // namespace

Metrics AceracAgent::update() {
    // Sums over the gradient steps of this call; names and order are fixed (the Trainer averages
    // them into progress.csv).
    static const char* kNames[] = {"losses/actor",         "losses/critic",
                                   "losses/bound_penalty", "train/td_mean",
                                   "train/td_abs_mean",    "train/td_std",
                                   "train/value_mean",     "train/target_mean",
                                   "train/psi_mean",       "train/psi_saturated",
                                   "train/log_ratio_mean", "train/log_ratio_abs_mean",
                                   "train/window_length",  "train/has_prev",
                                   "train/actor_mean_abs", "train/actor_out_of_bounds",
                                   "grad/actor_norm",      "grad/critic_norm"};
    constexpr size_t kCount = sizeof(kNames) / sizeof(kNames[0]);
    std::vector<double> sums(kCount, 0.0);
    const LossConstants constants{options_.alpha(),         options_.sigma(),
                                  options_.gamma(),         options_.b(),
                                  options_.bound_penalty(), options_.reward_scale()};
    const int64_t steps = options_.gradient_steps();
    for (int64_t s = 0; s < steps; ++s) {
        Windows windows = sampler_.sample(replay_, options_.batch_size());
        WindowBatch batch = gather_window_batch(replay_, windows);
        // The actor's and the critic's halves share no parameters and meet only in the constants
        // TD and ψ, so each half runs forward, then backward and Adam, on its own thread (with
        // one update thread, both run here in turn; the numbers are the same).
        ActorTerms actor_half;
        CriticTerms critic_half;
        update_pool_->parallel_for(2, [&](int half) {
            if (half == 0) {
                actor_half = actor_terms(actor_, batch, precisions_, constants);
            } else {
                critic_half = critic_terms(critic_, batch);
            }
        });
        AceracLosses losses = combine_terms(actor_half, critic_half, batch, constants);
        double actor_grad = 0, critic_grad = 0;
        update_pool_->parallel_for(2, [&](int half) {
            if (half == 0) {
                actor_optimizer_->zero_grad();
                losses.actor.backward();
                actor_grad = grad_norm(actor_->parameters());
                actor_optimizer_->step();
            } else {
                critic_optimizer_->zero_grad();
                losses.critic.backward();
                critic_grad = grad_norm(critic_->parameters());
                critic_optimizer_->step();
            }
        });
        ++gradient_steps_done_;

        // Metrics over the valid prefixes only, gathered into one tensor (one sync).
        torch::NoGradGuard no_grad;
        const auto valid = batch.valid;
        const auto n_valid = valid.sum();
        const auto td = torch::where(valid > 0, losses.td, torch::zeros_like(losses.td));
        const auto td_mean = td.sum() / n_valid;
        const auto td_sq = (td.square()).sum() / n_valid;
        const auto target = (losses.td + losses.value.unsqueeze(1)) * valid;
        const auto abs_mean = losses.mean_now.abs().mean(2);
        const auto stats =
            torch::stack(
                {
                    losses.actor.detach(),
                    losses.critic.detach(),
                    losses.penalty,
                    td_mean,
                    td.abs().sum() / n_valid,
                    (td_sq - td_mean.square()).clamp_min(0).sqrt(),
                    losses.value.mean(),
                    target.sum() / n_valid,
                    (losses.psi * valid).sum() / n_valid,
                    ((losses.psi > 0.99 * options_.b()).to(valid.scalar_type()) * valid).sum() /
                        n_valid,
                    losses.log_ratio.sum() / n_valid,
                    losses.log_ratio.abs().sum() / n_valid,
                    valid.sum(1).mean(),
                    batch.has_prev.mean(),
                    (abs_mean * valid).sum() / valid.sum(),
                    ((losses.mean_now.abs() > 1.0).to(valid.scalar_type()).mean(2) * valid).sum() /
                        valid.sum(),
                })
                .to(torch::kFloat64);
        const double* p = stats.data_ptr<double>();
        for (size_t i = 0; i + 2 < kCount; ++i) sums[i] += p[i];
        sums[kCount - 2] += actor_grad;
        sums[kCount - 1] += critic_grad;
    }
    Metrics m;
    for (size_t i = 0; i < kCount; ++i) m.add(kNames[i], sums[i] / steps);
    return m;
}

// =================================== checkpoints ===================================

void AceracAgent::save(torch::serialize::OutputArchive& archive) const {
    write_sub(archive, "actor", *actor_);
    write_sub(archive, "critic", *critic_);
    write_sub(archive, "actor_optimizer", *actor_optimizer_);
    write_sub(archive, "critic_optimizer", *critic_optimizer_);
    replay_.save(archive, "replay/");
    noise_.save(archive, "noise/");
    archive.write("sampler_rng", sampler_.generator().get_state());
    archive.write("counters", torch::tensor({env_steps_, gradient_steps_done_,
                                             static_cast<int64_t>(has_last_mean_)}));
    archive.write("last_mean", has_last_mean_ ? last_mean_ : torch::zeros({num_envs_, act_dim_}));
}

void AceracAgent::load(torch::serialize::InputArchive& archive) {
    read_sub(archive, "actor", *actor_);
    read_sub(archive, "critic", *critic_);
    read_sub(archive, "actor_optimizer", *actor_optimizer_);
    read_sub(archive, "critic_optimizer", *critic_optimizer_);
    replay_.load(archive, "replay/");
    noise_.load(archive, "noise/");
    sampler_.generator().set_state(read_tensor(archive, "sampler_rng"));
    const torch::Tensor counters = read_tensor(archive, "counters");
    env_steps_ = counters[0].item<int64_t>();
    gradient_steps_done_ = counters[1].item<int64_t>();
    has_last_mean_ = counters[2].item<int64_t>() != 0;
    last_mean_ = read_tensor(archive, "last_mean");
}

}  // namespace acerac
