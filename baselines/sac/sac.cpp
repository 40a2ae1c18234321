// Soft Actor-Critic, top to bottom: options, networks, the squashed Gaussian, acting, storing,
// the losses and one gradient step, checkpoints. Equation numbers refer to Haarnoja et al. 2018b
// (arXiv 1812.05905).
#include "baselines/sac/sac.h"

#include <torch/torch.h>

#include <cmath>
#include <future>
#include <stdexcept>

#include "acerac/core/agent/option_checks.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/base/strings.h"

namespace acerac::sac {

// ---------------------------------------------------------------------------------------------
// Networks: ReLU MLPs with LibTorch's default initialisation, as Haarnoja's and most PyTorch SAC
// code (the normc scheme is the ACER family's, not SAC's).
// ---------------------------------------------------------------------------------------------

namespace {

// --alpha-lr, or --lr when it is 0.
double temperature_lr(const SacOptions& options) {
    return options.alpha_lr() > 0 ? options.alpha_lr() : options.lr();
}

MlpOptions network(int64_t in, int64_t out, const SacOptions& options) {
    return mlp_options(in, out, options.network(), /*normc_scale=*/0.0);
}

constexpr double kLogStdMin = -20.0;
constexpr double kLogStdMax = 2.0;
// SB3's SAC actor clips the gSDE mean (before tanh) to [-2, 2]: tanh(2) = 0.96 leaves the
// exploration room before the bounds.
constexpr double kGsdeMeanClip = 2.0;

}  // namespace

ActorImpl::ActorImpl(int obs_dim, int act_dim, const SacOptions& options)
    : mlp_(register_module(
          "mlp", Mlp(network(obs_dim, options.noise().gsde() ? act_dim : 2 * act_dim, options)))),
      act_dim_(act_dim) {}

MlpOutput ActorImpl::forward_sde(const torch::Tensor& obs) {
    MlpOutput out = mlp_->forward_with_features(obs);
    out.output = out.output.clamp(-kGsdeMeanClip, kGsdeMeanClip);
    return out;
}

std::pair<torch::Tensor, torch::Tensor> ActorImpl::forward(const torch::Tensor& obs) {
    torch::Tensor out = mlp_->forward(obs);
    return {out.narrow(1, 0, act_dim_),
            out.narrow(1, act_dim_, act_dim_).clamp(kLogStdMin, kLogStdMax)};
}

// ---------------------------------------------------------------------------------------------
// The tanh-squashed Gaussian (appendix C) and the three objectives
// ---------------------------------------------------------------------------------------------

torch::Tensor squashed_gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                         const torch::Tensor& pre_tanh) {
    const double log_sqrt_2pi = 0.5 * std::log(2.0 * M_PI);
    torch::Tensor z = (pre_tanh - mean) * torch::exp(-log_std);
    torch::Tensor gaussian = -0.5 * z.pow(2) - log_std - log_sqrt_2pi;
    // log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)): exact, and finite for large |u|.
    torch::Tensor log_det =
        2.0 * (std::log(2.0) - pre_tanh - torch::nn::functional::softplus(-2.0 * pre_tanh));
    return (gaussian - log_det).sum(1);
}

SquashedSample squashed_gaussian_sample(const torch::Tensor& mean, const torch::Tensor& log_std,
                                        const torch::Tensor& noise) {
    // Reparameterisation (eq. 11): u = mean + std * noise keeps the sample differentiable.
    torch::Tensor u = mean + torch::exp(log_std) * noise;
    return {torch::tanh(u), squashed_gaussian_log_prob(mean, log_std, u)};
}

torch::Tensor soft_q_target(const torch::Tensor& reward, const torch::Tensor& terminated,
                            const torch::Tensor& next_q1, const torch::Tensor& next_q2,
                            const torch::Tensor& next_log_prob, double alpha, double gamma,
                            double reward_scale) {
    torch::Tensor soft_value = torch::min(next_q1, next_q2) - alpha * next_log_prob;
    return reward_scale * reward + gamma * (1.0 - terminated) * soft_value;
}

torch::Tensor actor_loss(const torch::Tensor& log_prob, const torch::Tensor& q1,
                         const torch::Tensor& q2, double alpha) {
    return (alpha * log_prob - torch::min(q1, q2)).mean();
}

torch::Tensor alpha_loss(const torch::Tensor& log_alpha, const torch::Tensor& log_prob,
                         double target_entropy) {
    return -(log_alpha * (log_prob + target_entropy).detach()).mean();
}

// ---------------------------------------------------------------------------------------------
// Agent: construction (make_agent seeds the initial weights from the agent's seed)
// ---------------------------------------------------------------------------------------------

SacAgent::SacAgent(const AgentContext& context, const SacOptions& options)
    : OffPolicyAgent(context, option_checks::validated(options).off_policy(), options.gamma()),
      options_(options),
      target_entropy_(options.target_entropy_per_dim() * context.spec.act_dim),
      noise_(options_.noise().gsde() ? nullptr
                                     : make_noise(options_.noise(), context, exploration_rng())),
      update_pool_(std::make_unique<ThreadPool>(
          options_.simultaneous() ? std::min(context.update_threads, 2) : 1)) {
    actor_ = Actor(obs_dim(), act_dim(), options_);
    critics_ = std::make_unique<TwinQ>(obs_dim(), act_dim(), options_.network());
    log_alpha_ = torch::full({1}, std::log(options_.init_alpha())).set_requires_grad(true);

    actor_params_ = actor_->parameters();
    if (options_.noise().gsde()) {  // log σ per feature x action, learned with the actor
        sde_ = std::make_unique<StateDependentNoise>(actor_->feature_dim(), act_dim(),
                                                     options_.noise().gsde_settings());
        sde_acting_ = std::make_unique<GsdeActing>(num_envs(), options_.noise().sde_sample_freq());
        actor_params_.push_back(sde_->log_std());
    }
    const auto adam = torch::optim::AdamOptions(options_.lr());
    actor_optimizer_ = std::make_unique<torch::optim::Adam>(actor_params_, adam);
    q_optimizer_ = std::make_unique<torch::optim::Adam>(critics_->parameters(), adam);
    alpha_optimizer_ =
        std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{log_alpha_},
                                             torch::optim::AdamOptions(temperature_lr(options_)));
}

double SacAgent::alpha() const { return std::exp(log_alpha_.item<double>()); }

// ---------------------------------------------------------------------------------------------
// Acting (the base stores the transitions: next_obs is the true final observation at episode
// ends, and only `terminated` stops the bootstrap, so truncations bootstrap)
// ---------------------------------------------------------------------------------------------

torch::Tensor SacAgent::select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                      ActMode mode) {
    torch::NoGradGuard no_grad;
    const torch::Tensor x = obs.to(torch::kFloat32);
    if (mode == ActMode::kDeterministic) {
        return torch::tanh(sde_ ? actor_->forward_sde(x).output : actor_->forward(x).first);
    }
    // Uniform actions fill the buffer with broad coverage before the critics are trained.
    if (options_.uniform_warmup() && warming_up()) return uniform_actions(x.size(0));
    if (sde_) {
        const MlpOutput out = actor_->forward_sde(x);
        // Each step starts a collection here (one step between updates): <= 0 draws every step.
        const int64_t freq = options_.noise().sde_sample_freq();
        sde_acting_->before_step(*sde_, env_steps() / num_envs(), freq <= 0, exploration_rng());
        return torch::tanh(out.output + sde_acting_->noise(sde_->features(out.features)));
    }
    auto [mean, log_std] = actor_->forward(x);
    // ε from the noise process (white by default: the same draws as randn from this stream).
    return squashed_gaussian_sample(mean, log_std, noise_->sample(episode_start)).action;
}

// ---------------------------------------------------------------------------------------------
// One gradient step: critics, actor, temperature, targets
// ---------------------------------------------------------------------------------------------

torch::Tensor SacAgent::critic_target(const torch::Tensor& reward, const torch::Tensor& next_obs,
                                      const torch::Tensor& terminated,
                                      torch::Generator& generator) {
    Minibatch batch;
    batch.reward = reward;
    batch.next_obs = next_obs;
    batch.terminated = terminated;
    if (sde_) {
        batch.theta = sde_->draw(1, generator);
    } else {
        batch.next_noise = torch::randn({next_obs.size(0), act_dim()}, generator, torch::kFloat32);
    }
    return critic_target(batch);
}

SquashedSample SacAgent::policy_sample(const torch::Tensor& obs, const torch::Tensor& noise,
                                       const torch::Tensor& theta) {
    if (!sde_) {
        auto [mean, log_std] = actor_->forward(obs);
        return squashed_gaussian_sample(mean, log_std, noise);
    }
    // u = μ(s) + θᵀz(s), whose density per state is N(μ, Σ_i z_i² σ_ij²) (docs/noise.md#gsde).
    const MlpOutput out = actor_->forward_sde(obs);
    const torch::Tensor z = sde_->features(out.features);
    const torch::Tensor u = out.output + StateDependentNoise::noise(z, theta);
    return {torch::tanh(u), squashed_gaussian_log_prob(out.output, sde_->state_log_std(z), u)};
}

torch::Tensor SacAgent::critic_target(const Minibatch& batch) {
    return critic_target(batch, next_action(batch), alpha());
}

SquashedSample SacAgent::next_action(const Minibatch& batch) {
    torch::NoGradGuard no_grad;
    return policy_sample(batch.next_obs, batch.next_noise, batch.theta);
}

torch::Tensor SacAgent::critic_target(const Minibatch& batch, const SquashedSample& next,
                                      double alpha) {
    torch::NoGradGuard no_grad;
    // RLlib's no_done_at_end stored every step as not done: the target bootstraps everywhere.
    const torch::Tensor done = options_.bootstrap_at_termination()
                                   ? torch::zeros_like(batch.terminated)
                                   : batch.terminated;
    const TwinValues next_q = critics_->target(batch.next_obs, next.action);
    return soft_q_target(batch.reward, done, next_q.q1, next_q.q2, next.log_prob, alpha,
                         options_.gamma(), options_.reward_scale());
}

// Critics (eq. 5): regress both Q's on the soft target built from the target critics.
SacAgent::CriticResult SacAgent::critic_half(const Minibatch& batch,
                                             const std::function<torch::Tensor()>& target,
                                             const std::function<void()>& before_step) {
    const TwinValues q = critics_->online(batch.obs, batch.action);
    const torch::Tensor y = target();
    torch::Tensor loss = 0.5 * (q.q1 - y).pow(2).mean() + 0.5 * (q.q2 - y).pow(2).mean();
    q_optimizer_->zero_grad();
    loss.backward();
    before_step();
    q_optimizer_->step();
    return {loss, q.q1, gradient_norm(q_optimizer_->param_groups()[0].params())};
}

// Actor (eq. 7) through the critics as they are now. The backward reaches only the actor's
// parameters (`inputs`): the critics' gradients are neither computed nor touched, which is what
// lets the critic half accumulate its own at the same time.
SacAgent::ActorResult SacAgent::actor_half(const Minibatch& batch, double alpha,
                                           const std::function<void()>& after_backward) {
    SquashedSample pi = policy_sample(batch.obs, batch.pi_noise, batch.theta);
    const TwinValues q = critics_->online(batch.obs, pi.action);
    torch::Tensor loss = actor_loss(pi.log_prob, q.q1, q.q2, alpha);
    actor_optimizer_->zero_grad();
    loss.backward({}, c10::nullopt, false, actor_params_);
    after_backward();
    ActorResult result{loss, pi.log_prob, torch::zeros({}), gradient_norm(actor_params_)};
    actor_step(result);
    return result;
}

// The temperature (eq. 18) learns from the actor half's samples of pi.
void SacAgent::actor_step(ActorResult& actor) {
    actor_optimizer_->step();
    if (options_.auto_alpha()) {
        actor.alpha_loss = alpha_loss(log_alpha_, actor.log_prob, target_entropy_);
        alpha_optimizer_->zero_grad();
        actor.alpha_loss.backward();
        alpha_optimizer_->step();
    }
}

void SacAgent::schedule_step_sizes() {
    const double lr = linear_decay(options_.lr(), options_.lr_decay_steps());
    set_learning_rate(*actor_optimizer_, lr);
    set_learning_rate(*q_optimizer_, lr);
    set_learning_rate(*alpha_optimizer_,
                      linear_decay(temperature_lr(options_), options_.lr_decay_steps()));
}

Metrics SacAgent::gradient_step() {
    if (options_.lr_decay_steps() > 0) schedule_step_sizes();
    const ReplayIndex index =
        UniformSampler::sample(replay(), off_policy_options().batch_size(), sampling_rng());
    Minibatch batch{UniformSampler::transitions(replay(), index), {}, {}, {}};
    // Both draws before any network runs, so the two halves never share the stream. gSDE: one
    // matrix for the step (SB3's reset_noise()), shared by a' and a, θ = σ ⊙ ξ reaching log σ.
    if (sde_) {
        batch.theta = sde_->draw(1, sampling_rng());
    } else {
        const std::vector<int64_t> shape{batch.obs.size(0), act_dim()};
        batch.next_noise = torch::randn(shape, sampling_rng(), torch::kFloat32);
        batch.pi_noise = torch::randn(shape, sampling_rng(), torch::kFloat32);
    }
    const double alpha = this->alpha();

    CriticResult critic;
    ActorResult actor;
    if (!options_.simultaneous()) {
        critic = critic_half(
            batch, [&] { return critic_target(batch); }, [] {});
        actor = actor_half(batch, alpha, [] {});
    } else {
        // Every loss reads the step's starting weights. The actor half draws a' first and hands
        // it to the critic half, which meanwhile runs its own forward passes and then the target
        // critics; the critics' Adam step waits until the actor's backward has read their
        // weights; the actor's own steps need not wait for anything. The actor half is item 0:
        // with one update thread it runs first and nothing waits.
        std::promise<SquashedSample> next_drawn;
        std::promise<void> actor_backward_done;
        std::future<SquashedSample> next = next_drawn.get_future();
        std::shared_future<void> critics_free = actor_backward_done.get_future().share();
        update_pool_->in_parallel(
            [&] {
                // A throw before a signal breaks its promise, which wakes the critic half.
                std::promise<SquashedSample> hand_over = std::move(next_drawn);
                std::promise<void> signal = std::move(actor_backward_done);
                hand_over.set_value(next_action(batch));
                actor = actor_half(batch, alpha, [&] { signal.set_value(); });
            },
            [&] {
                critic = critic_half(
                    batch, [&] { return critic_target(batch, next.get(), alpha); },
                    [&] { critics_free.get(); });
            });
    }

    // Targets follow the online critics by Polyak averaging (this step counted from 1).
    if ((gradient_steps_done() + 1) % options_.target_update_interval() == 0) {
        critics_->soft_update(options_.tau());
    }

    TensorMetrics m;
    m.add("loss/critic", critic.loss);
    m.add("loss/actor", actor.loss);
    m.add("loss/alpha", actor.alpha_loss);
    m.add("train/alpha", alpha);
    if (options_.lr_decay_steps() > 0) {
        m.add("train/lr", actor_optimizer_->param_groups()[0].options().get_lr());
    }
    m.add("train/q_mean", critic.q1.mean());
    m.add("train/entropy", -actor.log_prob.mean());
    m.add("grad/actor_norm", actor.grad_norm);
    m.add("grad/critic_norm", critic.grad_norm);
    return m.read();
}

// ---------------------------------------------------------------------------------------------
// Checkpoints: networks, optimisers, temperature (the base saves replay, streams, counters)
// ---------------------------------------------------------------------------------------------

void SacAgent::learner_state(StateArchive& state) {
    state.module("actor", *actor_);
    critics_->state(state);
    state.optimizer("optimizer/actor", *actor_optimizer_);
    state.optimizer("optimizer/critic", *q_optimizer_);
    state.optimizer("optimizer/alpha", *alpha_optimizer_);
    state.tensor("log_alpha", log_alpha_);
    if (sde_) {
        state.tensor("gsde/log_std", sde_->log_std());
        sde_acting_->state(state, "gsde/acting/", *sde_);
    } else {
        state.part("noise/", *noise_);
    }
}

ACERAC_REGISTER_AGENT("sac", SacAgent, SacOptions, "Soft Actor-Critic (Haarnoja et al. 2018)");

}  // namespace acerac::sac
