// ACER as the ACERAC authors coded it (acerac-notes.md §8), top to bottom: options, networks,
// acting, the replay and its trajectory sampler, truncated weights, the TD coefficient, the
// losses and one gradient step, checkpoints.
#include "baselines/acer/acer.h"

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
using option_checks::require_positive_finite;

void AcerOptions::validate() const {
    if (!(gamma_ >= 0 && gamma_ <= 1))
        bad_flag("gamma", format_double(gamma_), "must be in [0, 1]");
    require_positive("action_std", action_std_);
    require_positive("actor_lr", actor_lr_);
    require_positive("critic_lr", critic_lr_);
    if (!(lambda_ >= 0 && lambda_ < 1)) {
        bad_flag("lambda", format_double(lambda_), "must be in [0, 1)");
    }
    require_positive("b", b_);
    require_at_least("memory_size", memory_size_, 1);
    require_at_least("batch_size", batch_size_, 1);
    require_at_least("gradient_steps", gradient_steps_, 1);
    require_at_least("learning_starts", learning_starts_, 1);
    if (!(bound_penalty_ >= 0)) {
        bad_flag("bound_penalty", format_double(bound_penalty_), "must be >= 0");
    }
    require_positive_finite("reward_scale", reward_scale_);
    if (hidden_.empty()) bad_flag("hidden", "empty", "needs at least one layer");
    for (int64_t h : hidden_) require_at_least("hidden", h, 1);
    if (activation_ != "relu" && activation_ != "tanh") {
        bad_flag("activation", "'" + activation_ + "'", "must be relu or tanh");
    }
}

namespace acer {

// ---------------------------------------------------------------------------------------------
// Trajectories, weights and the TD coefficient
// ---------------------------------------------------------------------------------------------

Trajectories trajectory_windows(const ReplayStorage& storage, const torch::Tensor& start_rows,
                                const torch::Tensor& envs, int64_t max_length) {
    if (max_length < 1) throw std::invalid_argument("trajectory_windows: max_length < 1");
    const auto i64 = torch::TensorOptions().dtype(torch::kInt64);
    torch::Tensor k = torch::arange(max_length, i64);
    torch::Tensor rows = torch::remainder(start_rows.unsqueeze(1) + k, storage.capacity());
    torch::Tensor env = envs.unsqueeze(1);
    torch::Tensor ended = torch::logical_or(storage.field("terminated").index({rows, env}),
                                            storage.field("truncated").index({rows, env}));
    // Step k >= 1 is cut if step k-1 ended its episode or if row k is the write cursor; a cut
    // removes every later step too (cumulative sum of the cuts).
    torch::Tensor cut = torch::zeros_like(ended);
    if (max_length > 1) {
        cut.narrow(1, 1, max_length - 1)
            .copy_(torch::logical_or(ended.narrow(1, 0, max_length - 1),
                                     rows.narrow(1, 1, max_length - 1) == storage.cursor()));
    }
    torch::Tensor valid = cut.to(torch::kInt64).cumsum(1) == 0;
    return {rows, envs, valid.to(torch::kFloat32), valid.sum(1)};
}

int64_t sample_max_length(double lambda, torch::Generator& generator) {
    if (lambda <= 0) return 2;  // Geometric(1) is always 1
    // Inverse CDF of Geometric(p = 1 - lambda): ceil(log(U) / log(1 - p)), U in (0, 1].
    const double u = 1.0 - torch::rand({1}, generator, torch::kFloat64).item<double>();
    const double k = std::ceil(std::log(u) / std::log(lambda));
    return static_cast<int64_t>(std::max(1.0, k)) + 1;
}

torch::Tensor truncated_weights(const torch::Tensor& log_ratio, const torch::Tensor& mask,
                                double b) {
    // Cumulative products in log space (sums), then the hard cap; exp may overflow to inf,
    // which the cap turns into b.
    torch::Tensor cumulative = torch::exp((log_ratio * mask).cumsum(1));
    return torch::clamp_max(cumulative, b) * mask;
}

torch::Tensor td_coefficient(const torch::Tensor& rewards, const torch::Tensor& values,
                             const torch::Tensor& next_values, const torch::Tensor& terminated,
                             const torch::Tensor& weights, double gamma) {
    const int64_t m = rewards.size(1);
    torch::Tensor discounts = torch::pow(gamma, torch::arange(m, rewards.options()));
    torch::Tensor td = rewards + gamma * (1.0 - terminated) * next_values - values;
    // weights are zero past each trajectory's end, which also drops the padded steps.
    return (discounts * td * weights).sum(1);
}

torch::Tensor bound_penalty(const torch::Tensor& mean) {
    return torch::relu(mean.abs() - 1.0).pow(2).sum(-1);
}

}  // namespace acer

// ---------------------------------------------------------------------------------------------
// Agent: networks as the authors' (tanh MLPs, normc 1.0 on every layer, zero biases), the
// fixed-std Gaussian policy, Keras-default Adam (eps 1e-7)
// ---------------------------------------------------------------------------------------------

namespace {

MlpOptions mlp_options(int64_t in, int64_t out, const AcerOptions& options) {
    MlpOptions m;
    m.in = in;
    m.out = out;
    m.hidden = options.hidden();
    m.activation = parse_activation(options.activation());
    m.normc_scale = 1.0;
    return m;
}

constexpr uint64_t kSamplerStream = 0x9E3779B97F4A7C15ULL;
constexpr uint64_t kNoiseStream = 0xD1B54A32D192ED03ULL;

}  // namespace

AcerAgent::AcerAgent(const AgentContext& context, const AcerOptions& options)
    : options_(options),
      obs_dim_(context.spec.obs_dim),
      act_dim_(context.spec.act_dim),
      num_envs_(context.num_envs),
      replay_((options.memory_size() + context.num_envs - 1) / context.num_envs, context.num_envs,
              {{"obs", {context.spec.obs_dim}, torch::kFloat32},
               {"action", {context.spec.act_dim}, torch::kFloat32},
               {"reward", {}, torch::kFloat32},
               {"next_obs", {context.spec.obs_dim}, torch::kFloat32},
               {"terminated", {}, torch::kBool},
               {"truncated", {}, torch::kBool},
               // log pi_old(a_t|s_t): the authors store the density itself; its log gives the
               // same ratios without underflow in many dimensions.
               {"log_prob", {}, torch::kFloat32}}),
      sampler_(context.seed ^ kSamplerStream),
      generator_(at::detail::createCPUGenerator(context.seed ^ kNoiseStream)) {
    options_.validate();
    {
        ScopedGlobalSeed seeded(context.seed);
        actor_ = Mlp(mlp_options(obs_dim_, act_dim_, options_));
        critic_ = Mlp(mlp_options(obs_dim_, 1, options_));
    }
    actor_optimizer_ = std::make_unique<torch::optim::Adam>(
        actor_->parameters(), torch::optim::AdamOptions(options_.actor_lr()).eps(1e-7));
    critic_optimizer_ = std::make_unique<torch::optim::Adam>(
        critic_->parameters(), torch::optim::AdamOptions(options_.critic_lr()).eps(1e-7));
}

torch::Tensor AcerAgent::log_prob(const torch::Tensor& mean, const torch::Tensor& action) const {
    const double s = options_.action_std();
    const double log_norm = act_dim_ * (std::log(s) + 0.5 * std::log(2.0 * M_PI));
    return -0.5 * ((action - mean) / s).pow(2).sum(-1) - log_norm;
}

// ---------------------------------------------------------------------------------------------
// Acting and storing: a = A(s) + sigma * eps, unclipped (the env clips; the stored action keeps
// the density exact, notes §6)
// ---------------------------------------------------------------------------------------------

torch::Tensor AcerAgent::act(const torch::Tensor& obs, const torch::Tensor&, ActMode mode) {
    torch::NoGradGuard no_grad;
    torch::Tensor mean = actor_->forward(obs.to(torch::kFloat32));
    if (mode == ActMode::kDeterministic) return mean;
    pending_mean_ = mean;
    return mean + options_.action_std() * torch::randn(mean.sizes(), generator_, torch::kFloat32);
}

void AcerAgent::observe(const StepBatch& batch) {
    if (!pending_mean_.defined() || pending_mean_.size(0) != batch.action.size(0)) {
        throw std::logic_error("ACER observe() without a matching act(kExplore)");
    }
    replay_.add({{"obs", batch.obs},
                 {"action", batch.action},
                 {"reward", batch.reward},
                 {"next_obs", batch.next_obs},
                 {"terminated", batch.terminated},
                 {"truncated", batch.truncated},
                 {"log_prob", log_prob(pending_mean_, batch.action)}});
    pending_mean_ = torch::Tensor();
    env_steps_ += num_envs_;
}

bool AcerAgent::ready_to_update() const { return env_steps_ >= options_.learning_starts(); }

Metrics AcerAgent::update() {
    const int64_t steps = options_.gradient_steps() * num_envs_;
    Metrics mean;
    for (int64_t k = 0; k < steps; ++k) mean.accumulate(gradient_step());
    mean.divide(static_cast<double>(steps));
    return mean;
}

// ---------------------------------------------------------------------------------------------
// One gradient step: B trajectories of one random length, the coefficient d from the truncated
// weights, and the two semi-gradient losses on the first step of each trajectory (notes §8)
// ---------------------------------------------------------------------------------------------

Metrics AcerAgent::gradient_step() {
    const int64_t B = options_.batch_size();
    const int64_t m = acer::sample_max_length(options_.lambda(), sampler_.generator());
    const ReplayIndex start = sampler_.sample(replay_, B);
    const acer::Trajectories traj = acer::trajectory_windows(replay_, start.row, start.env, m);
    auto gather = [&](const char* name) {
        return replay_.field(name).index({traj.rows, traj.env.unsqueeze(1)});
    };
    const torch::Tensor obs = gather("obs");  // [B, m, obs_dim]
    const torch::Tensor actions = gather("action");
    const torch::Tensor rewards = gather("reward") * (traj.mask * options_.reward_scale());
    const torch::Tensor terminated = gather("terminated").to(torch::kFloat32);
    const torch::Tensor old_log_prob = gather("log_prob");
    const torch::Tensor flat_obs = obs.reshape({B * m, obs_dim_});

    torch::Tensor d, weights;
    {
        torch::NoGradGuard no_grad;
        torch::Tensor means = actor_->forward(flat_obs).reshape({B, m, act_dim_});
        weights = acer::truncated_weights(log_prob(means, actions) - old_log_prob, traj.mask,
                                          options_.b());
        torch::Tensor values = critic_->forward(flat_obs).reshape({B, m});
        // V(s_{i+1}) is V(obs[i+1]) inside the trajectory; after its last step it is V of that
        // step's stored next observation (the true final one if the episode ended there).
        torch::Tensor last = traj.length - 1;
        torch::Tensor last_next_obs =
            replay_.field("next_obs")
                .index({traj.rows.gather(1, last.unsqueeze(1)).squeeze(1), traj.env});
        torch::Tensor next_values = torch::zeros_like(values);
        if (m > 1) next_values.narrow(1, 0, m - 1).copy_(values.narrow(1, 1, m - 1));
        next_values.scatter_(1, last.unsqueeze(1), critic_->forward(last_next_obs));
        d = acer::td_coefficient(rewards, values * traj.mask, next_values * traj.mask,
                                 terminated * traj.mask, weights, options_.gamma());
    }

    // Actor: -log pi(a_0|s_0) d + the bound penalty on A(s_0).
    const torch::Tensor obs0 = obs.select(1, 0);
    torch::Tensor mean0 = actor_->forward(obs0);
    torch::Tensor actor_loss = (-log_prob(mean0, actions.select(1, 0)) * d +
                                options_.bound_penalty() * acer::bound_penalty(mean0))
                                   .mean();
    actor_optimizer_->zero_grad();
    actor_loss.backward();
    actor_optimizer_->step();

    // Critic: -V(s_0) d, a semi-gradient step towards the weighted multi-step target.
    torch::Tensor v0 = critic_->forward(obs0).squeeze(1);
    torch::Tensor critic_loss = (-v0 * d).mean();
    critic_optimizer_->zero_grad();
    critic_loss.backward();
    critic_optimizer_->step();
    ++gradient_steps_;

    Metrics out;
    out.add("loss/actor", actor_loss.item<double>());
    out.add("loss/critic", critic_loss.item<double>());
    out.add("d_abs_mean", d.abs().mean().item<double>());
    out.add("value_mean", v0.mean().item<double>());
    out.add("trajectory_length", traj.length.to(torch::kFloat64).mean().item<double>());
    out.add("weight_first_mean", weights.select(1, 0).mean().item<double>());
    // Mean |A(s)|: above 1 the env's clipping hides the policy's drift from the return.
    out.add("policy_mean_abs", mean0.detach().abs().mean().item<double>());
    return out;
}

// ---------------------------------------------------------------------------------------------
// Checkpoints: networks, optimisers, replay, generators, counters
// ---------------------------------------------------------------------------------------------

void AcerAgent::save(torch::serialize::OutputArchive& archive) const {
    write_sub(archive, "actor", *actor_);
    write_sub(archive, "critic", *critic_);
    write_sub(archive, "actor_optimizer", *actor_optimizer_);
    write_sub(archive, "critic_optimizer", *critic_optimizer_);
    replay_.save(archive, "replay_");
    archive.write("rng_noise", generator_.get_state());
    archive.write("rng_sampler", sampler_.generator().get_state());
    archive.write("counters", torch::tensor({env_steps_, gradient_steps_}));
}

void AcerAgent::load(torch::serialize::InputArchive& archive) {
    auto read = [&](const char* key) { return read_tensor(archive, key); };
    read_sub(archive, "actor", *actor_);
    read_sub(archive, "critic", *critic_);
    read_sub(archive, "actor_optimizer", *actor_optimizer_);
    read_sub(archive, "critic_optimizer", *critic_optimizer_);
    replay_.load(archive, "replay_");
    generator_.set_state(read("rng_noise"));
    sampler_.generator().set_state(read("rng_sampler"));
    torch::Tensor counters = read("counters");
    env_steps_ = counters[0].item<int64_t>();
    gradient_steps_ = counters[1].item<int64_t>();
    pending_mean_ = torch::Tensor();
}

}  // namespace acerac::baselines
