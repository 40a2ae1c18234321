// Soft Actor-Critic, top to bottom: options, networks, the squashed Gaussian, acting, storing,
// the losses and one gradient step, checkpoints. Equation numbers refer to Haarnoja et al. 2018b
// (arXiv 1812.05905).
#include "baselines/sac/sac.h"

#include <torch/torch.h>

#include <cmath>
#include <mutex>
#include <stdexcept>

#include "acerac/core/archive.h"
#include "acerac/core/option_checks.h"
#include "acerac/core/seeding.h"
#include "acerac/core/strings.h"

namespace acerac::baselines {

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

using option_checks::bad_flag;
using option_checks::require_at_least;
using option_checks::require_positive;

void SacOptions::validate() const {
    if (!(gamma_ >= 0 && gamma_ <= 1))
        bad_flag("gamma", format_double(gamma_), "must be in [0, 1]");
    require_positive("lr", lr_);
    require_at_least("memory_size", memory_size_, 1);
    require_at_least("batch_size", batch_size_, 1);
    if (!(tau_ > 0 && tau_ <= 1)) bad_flag("tau", format_double(tau_), "must be in (0, 1]");
    require_at_least("target_update_interval", target_update_interval_, 1);
    require_at_least("gradient_steps", gradient_steps_, 1);
    require_at_least("learning_starts", learning_starts_, 1);
    require_positive("reward_scale", reward_scale_);
    require_positive("init_alpha", init_alpha_);
    if (hidden_.empty()) bad_flag("hidden", "empty", "needs at least one layer");
    for (int64_t h : hidden_) require_at_least("hidden", h, 1);
    if (activation_ != "relu" && activation_ != "tanh") {
        bad_flag("activation", "'" + activation_ + "'", "must be relu or tanh");
    }
    if (!std::isfinite(target_entropy_per_dim_)) {
        bad_flag("target_entropy_per_dim", format_double(target_entropy_per_dim_),
                 "must be finite");
    }
}

namespace sac {

// ---------------------------------------------------------------------------------------------
// Networks: ReLU MLPs with LibTorch's default initialisation, as Haarnoja's and most PyTorch SAC
// code (the normc scheme is the ACER family's, not SAC's).
// ---------------------------------------------------------------------------------------------

namespace {

MlpOptions mlp_options(int64_t in, int64_t out, const SacOptions& options) {
    MlpOptions m;
    m.in = in;
    m.out = out;
    m.hidden = options.hidden();
    m.activation = parse_activation(options.activation());
    m.normc_scale = 0.0;
    return m;
}

constexpr double kLogStdMin = -20.0;
constexpr double kLogStdMax = 2.0;

}  // namespace

QNetworkImpl::QNetworkImpl(int obs_dim, int act_dim, const SacOptions& options)
    : mlp_(register_module("mlp", Mlp(mlp_options(obs_dim + act_dim, 1, options)))) {}

torch::Tensor QNetworkImpl::forward(const torch::Tensor& obs, const torch::Tensor& action) {
    return mlp_->forward(torch::cat({obs, action}, 1)).squeeze(1);
}

ActorImpl::ActorImpl(int obs_dim, int act_dim, const SacOptions& options)
    : mlp_(register_module("mlp", Mlp(mlp_options(obs_dim, 2 * act_dim, options)))),
      act_dim_(act_dim) {}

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

void soft_update(torch::nn::Module& target, const torch::nn::Module& online, double tau) {
    torch::NoGradGuard no_grad;
    auto t = target.parameters();
    auto o = online.parameters();
    if (t.size() != o.size()) throw std::logic_error("soft_update: different architectures");
    for (size_t i = 0; i < t.size(); ++i) t[i].lerp_(o[i], tau);
}

}  // namespace sac

// ---------------------------------------------------------------------------------------------
// Agent: construction
// ---------------------------------------------------------------------------------------------

namespace {

std::vector<ReplayField> replay_fields(int obs_dim, int act_dim) {
    return {{"obs", {obs_dim}, torch::kFloat32},
            {"action", {act_dim}, torch::kFloat32},
            {"reward", {}, torch::kFloat32},
            {"next_obs", {obs_dim}, torch::kFloat32},
            {"terminated", {}, torch::kBool}};
}

// Distinct streams for parameters, replay sampling and action noise, all from the one seed.
constexpr uint64_t kSamplerStream = 0x9E3779B97F4A7C15ULL;
constexpr uint64_t kNoiseStream = 0xD1B54A32D192ED03ULL;

}  // namespace

SacAgent::SacAgent(const AgentContext& context, const SacOptions& options)
    : options_(options),
      act_dim_(context.spec.act_dim),
      num_envs_(context.num_envs),
      target_entropy_(options.target_entropy_per_dim() * context.spec.act_dim),
      replay_((options.memory_size() + context.num_envs - 1) / context.num_envs, context.num_envs,
              replay_fields(context.spec.obs_dim, context.spec.act_dim)),
      sampler_(context.seed ^ kSamplerStream),
      generator_(at::detail::createCPUGenerator(context.seed ^ kNoiseStream)) {
    options_.validate();
    const int obs_dim = context.spec.obs_dim;
    {
        ScopedGlobalSeed seeded(context.seed);
        actor_ = sac::Actor(obs_dim, act_dim_, options_);
        q1_ = sac::QNetwork(obs_dim, act_dim_, options_);
        q2_ = sac::QNetwork(obs_dim, act_dim_, options_);
        q1_target_ = sac::QNetwork(obs_dim, act_dim_, options_);
        q2_target_ = sac::QNetwork(obs_dim, act_dim_, options_);
    }
    sac::soft_update(*q1_target_, *q1_, 1.0);  // targets start equal to the online critics
    sac::soft_update(*q2_target_, *q2_, 1.0);
    for (auto& p : q1_target_->parameters()) p.set_requires_grad(false);
    for (auto& p : q2_target_->parameters()) p.set_requires_grad(false);
    log_alpha_ = torch::full({1}, std::log(options_.init_alpha())).set_requires_grad(true);

    const auto adam = torch::optim::AdamOptions(options_.lr());
    actor_optimizer_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), adam);
    std::vector<torch::Tensor> q_params = q1_->parameters();
    for (auto& p : q2_->parameters()) q_params.push_back(p);
    q_optimizer_ = std::make_unique<torch::optim::Adam>(q_params, adam);
    alpha_optimizer_ =
        std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{log_alpha_}, adam);
}

double SacAgent::alpha() const { return std::exp(log_alpha_.item<double>()); }

// ---------------------------------------------------------------------------------------------
// Acting and storing
// ---------------------------------------------------------------------------------------------

torch::Tensor SacAgent::act(const torch::Tensor& obs, const torch::Tensor&, ActMode mode) {
    torch::NoGradGuard no_grad;
    const torch::Tensor x = obs.to(torch::kFloat32);
    if (mode == ActMode::kDeterministic) return torch::tanh(actor_->forward(x).first);
    if (options_.uniform_warmup() && env_steps_ < options_.learning_starts()) {
        // Uniform actions fill the buffer with broad coverage before the critics are trained.
        return torch::rand({x.size(0), act_dim_}, generator_, torch::kFloat32) * 2.0 - 1.0;
    }
    auto [mean, log_std] = actor_->forward(x);
    torch::Tensor noise = torch::randn(mean.sizes(), generator_, torch::kFloat32);
    return sac::squashed_gaussian_sample(mean, log_std, noise).action;
}

void SacAgent::observe(const StepBatch& batch) {
    // next_obs is the true final observation at episode ends; only `terminated` stops the
    // bootstrap, so time-limit truncations are bootstrapped (the "through truncation").
    replay_.add({{"obs", batch.obs},
                 {"action", batch.action},
                 {"reward", batch.reward},
                 {"next_obs", batch.next_obs},
                 {"terminated", batch.terminated}});
    env_steps_ += num_envs_;
}

bool SacAgent::ready_to_update() const { return env_steps_ >= options_.learning_starts(); }

// ---------------------------------------------------------------------------------------------
// Learning: one gradient step per environment step (per transition with several envs)
// ---------------------------------------------------------------------------------------------

Metrics SacAgent::update() {
    const int64_t steps = options_.gradient_steps() * num_envs_;
    Metrics mean;
    for (int64_t k = 0; k < steps; ++k) mean.accumulate(gradient_step());
    mean.divide(static_cast<double>(steps));
    return mean;
}

Metrics SacAgent::gradient_step() {
    const ReplayIndex index = sampler_.sample(replay_, options_.batch_size());
    const torch::Tensor obs = UniformSampler::gather(replay_, "obs", index);
    const torch::Tensor action = UniformSampler::gather(replay_, "action", index);
    const torch::Tensor reward = UniformSampler::gather(replay_, "reward", index);
    const torch::Tensor next_obs = UniformSampler::gather(replay_, "next_obs", index);
    const torch::Tensor terminated =
        UniformSampler::gather(replay_, "terminated", index).to(torch::kFloat32);
    const double alpha = this->alpha();

    // Critics (eq. 5): regress both Q's on the soft target built from the target critics.
    torch::Tensor target;
    {
        torch::NoGradGuard no_grad;
        auto [mean, log_std] = actor_->forward(next_obs);
        torch::Tensor noise = torch::randn(mean.sizes(), generator_, torch::kFloat32);
        sac::SquashedSample next = sac::squashed_gaussian_sample(mean, log_std, noise);
        target = sac::soft_q_target(reward, terminated, q1_target_->forward(next_obs, next.action),
                                    q2_target_->forward(next_obs, next.action), next.log_prob,
                                    alpha, options_.gamma(), options_.reward_scale());
    }
    torch::Tensor q1 = q1_->forward(obs, action);
    torch::Tensor q2 = q2_->forward(obs, action);
    torch::Tensor q_loss = 0.5 * (q1 - target).pow(2).mean() + 0.5 * (q2 - target).pow(2).mean();
    q_optimizer_->zero_grad();
    q_loss.backward();
    q_optimizer_->step();

    // Actor (eq. 7) through the freshly updated critics. The critics' parameters are frozen for
    // this pass so the backward computes only what the actor needs.
    for (auto* q : {&q1_, &q2_})
        for (auto& p : (*q)->parameters()) p.set_requires_grad(false);
    auto [mean, log_std] = actor_->forward(obs);
    torch::Tensor noise = torch::randn(mean.sizes(), generator_, torch::kFloat32);
    sac::SquashedSample pi = sac::squashed_gaussian_sample(mean, log_std, noise);
    torch::Tensor pi_loss = sac::actor_loss(pi.log_prob, q1_->forward(obs, pi.action),
                                            q2_->forward(obs, pi.action), alpha);
    actor_optimizer_->zero_grad();
    pi_loss.backward();
    actor_optimizer_->step();
    for (auto* q : {&q1_, &q2_})
        for (auto& p : (*q)->parameters()) p.set_requires_grad(true);

    // Temperature (eq. 18) on the same samples' log-probabilities.
    double a_loss_value = 0.0;
    if (options_.auto_alpha()) {
        torch::Tensor a_loss = sac::alpha_loss(log_alpha_, pi.log_prob, target_entropy_);
        alpha_optimizer_->zero_grad();
        a_loss.backward();
        alpha_optimizer_->step();
        a_loss_value = a_loss.item<double>();
    }

    // Targets follow the online critics by Polyak averaging.
    if (++gradient_steps_ % options_.target_update_interval() == 0) {
        sac::soft_update(*q1_target_, *q1_, options_.tau());
        sac::soft_update(*q2_target_, *q2_, options_.tau());
    }

    Metrics m;
    m.add("loss/q", q_loss.item<double>());
    m.add("loss/actor", pi_loss.item<double>());
    m.add("loss/alpha", a_loss_value);
    m.add("alpha", alpha);
    m.add("q_mean", q1.mean().item<double>());
    m.add("entropy", -pi.log_prob.mean().item<double>());
    return m;
}

// ---------------------------------------------------------------------------------------------
// Checkpoints: networks, optimisers, temperature, replay, generators, counters
// ---------------------------------------------------------------------------------------------

void SacAgent::save(torch::serialize::OutputArchive& archive) const {
    write_sub(archive, "actor", *actor_);
    write_sub(archive, "q1", *q1_);
    write_sub(archive, "q2", *q2_);
    write_sub(archive, "q1_target", *q1_target_);
    write_sub(archive, "q2_target", *q2_target_);
    write_sub(archive, "actor_optimizer", *actor_optimizer_);
    write_sub(archive, "q_optimizer", *q_optimizer_);
    write_sub(archive, "alpha_optimizer", *alpha_optimizer_);
    archive.write("log_alpha", log_alpha_.detach());
    replay_.save(archive, "replay_");
    archive.write("rng_noise", generator_.get_state());
    archive.write("rng_sampler", sampler_.generator().get_state());
    archive.write("counters", torch::tensor({env_steps_, gradient_steps_}));
}

void SacAgent::load(torch::serialize::InputArchive& archive) {
    read_sub(archive, "actor", *actor_);
    read_sub(archive, "q1", *q1_);
    read_sub(archive, "q2", *q2_);
    read_sub(archive, "q1_target", *q1_target_);
    read_sub(archive, "q2_target", *q2_target_);
    read_sub(archive, "actor_optimizer", *actor_optimizer_);
    read_sub(archive, "q_optimizer", *q_optimizer_);
    read_sub(archive, "alpha_optimizer", *alpha_optimizer_);
    auto read = [&](const char* key) { return read_tensor(archive, key); };
    {
        torch::NoGradGuard no_grad;
        log_alpha_.copy_(read("log_alpha"));  // in place: the optimiser holds this tensor
    }
    replay_.load(archive, "replay_");
    generator_.set_state(read("rng_noise"));
    sampler_.generator().set_state(read("rng_sampler"));
    torch::Tensor counters = read("counters");
    env_steps_ = counters[0].item<int64_t>();
    gradient_steps_ = counters[1].item<int64_t>();
}

}  // namespace acerac::baselines
