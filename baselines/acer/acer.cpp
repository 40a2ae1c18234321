// ACER as the ACERAC authors coded it (docs/baselines.md#acer), top to bottom: options, networks,
// acting, the replay and its trajectory sampler, truncated weights, the TD coefficient, the
// losses and one gradient step, checkpoints.
#include "baselines/acer/acer.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "acerac/core/agent/option_checks.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/base/strings.h"

namespace acerac::acer {

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

void AcerOptions::check() const {
    if (noise_.noise() != "white") {
        // docs/noise.md#acer: refused rather than run with silently wrong importance weights.
        option_checks::bad_flag(
            "noise", "'" + noise_.noise() + "'",
            "must be white for ACER: its per-step density ratios assume independent noise and "
            "are wrong for correlated noise (use --algo acerac, docs/noise.md#acer)");
    }
}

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

// ---------------------------------------------------------------------------------------------
// Agent: networks as the authors' (tanh MLPs, normc 1.0 on every layer, zero biases), the
// fixed-std Gaussian policy, Keras-default Adam (eps 1e-7)
// ---------------------------------------------------------------------------------------------

AcerAgent::AcerAgent(const AgentContext& context, const AcerOptions& options)
    // log pi_old(a_t|s_t) is stored at acting time: the authors store the density itself; its log
    // gives the same ratios without underflow in many dimensions.
    : OffPolicyAgent(context, option_checks::validated(options).off_policy(), options.gamma(),
                     {{"log_prob", {}, torch::kFloat32}}),
      options_(options),
      noise_(make_noise(options_.noise(), context, exploration_rng())),
      update_pool_(std::make_unique<ThreadPool>(std::min(context.update_threads, 2))) {
    actor_ = Mlp(mlp_options(obs_dim(), act_dim(), options_.network()));
    critic_ = Mlp(mlp_options(obs_dim(), 1, options_.network()));
    actor_optimizer_ = std::make_unique<torch::optim::Adam>(
        actor_->parameters(), torch::optim::AdamOptions(options_.actor_lr()).eps(1e-7));
    critic_optimizer_ = std::make_unique<torch::optim::Adam>(
        critic_->parameters(), torch::optim::AdamOptions(options_.critic_lr()).eps(1e-7));
}

torch::Tensor AcerAgent::log_prob(const torch::Tensor& mean, const torch::Tensor& action) const {
    const double s = options_.noise().noise_std();
    const double log_norm = act_dim() * (std::log(s) + 0.5 * std::log(2.0 * M_PI));
    return -0.5 * ((action - mean) / s).pow(2).sum(-1) - log_norm;
}

// ---------------------------------------------------------------------------------------------
// Acting: a = A(s) + sigma * eps, unclipped (the env clips; the stored action keeps the density
// exact: docs/acerac.md#actions-stored-unclipped)
// ---------------------------------------------------------------------------------------------

torch::Tensor AcerAgent::select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                       ActMode mode) {
    torch::NoGradGuard no_grad;
    torch::Tensor mean = actor_->forward(obs.to(torch::kFloat32));
    if (mode == ActMode::kDeterministic) return mean;
    torch::Tensor action = mean + noise_->sample(episode_start);  // white: sigma * randn
    remember("log_prob", log_prob(mean, action));
    return action;
}

// ---------------------------------------------------------------------------------------------
// One gradient step: B trajectories of one random length, the coefficient d from the truncated
// weights, and the two semi-gradient losses on the first step of each trajectory
// ---------------------------------------------------------------------------------------------

// The actor's and the critic's halves share no parameters and meet only in the constant d, so
// with update_threads 2 each runs on its own thread: first the no-grad passes behind d (the
// weights need A, the TD errors V), then each loss's forward, backward and Adam step. Everything
// random (the length, the starts) is drawn before, and the halves read only the gathered replay
// rows and d, none with autograd history; with one update thread both halves run here in turn and
// the numbers are the same (docs/performance.md#threads).
AcerAgent::Targets AcerAgent::targets(const Trajectories& traj) {
    torch::NoGradGuard no_grad;
    const int64_t B = traj.rows.size(0), m = traj.rows.size(1);
    // Step k of trajectory b: replay row rows[b, k] of env column env[b], fields [B, m, ...].
    const ReplayIndex steps_index{traj.rows, traj.env.unsqueeze(1)};
    const TransitionBatch steps = UniformSampler::transitions(replay(), steps_index);
    const torch::Tensor old_log_prob = UniformSampler::gather(replay(), "log_prob", steps_index);
    const torch::Tensor flat_obs = steps.obs.reshape({B * m, obs_dim()});
    const torch::Tensor rewards = steps.reward * (traj.mask * options_.reward_scale());
    const torch::Tensor& terminated = steps.terminated;
    const torch::Tensor& actions = steps.action;
    // V(s_{i+1}) is V(obs[i+1]) inside the trajectory; after its last step it is V of that
    // step's stored next observation (the true final one if the episode ended there).
    const torch::Tensor last = traj.length - 1;
    const torch::Tensor last_next_obs =
        steps.next_obs.index({torch::arange(B, torch::kInt64), last});
    torch::Tensor weights, values, last_values;
    update_pool_->in_parallel(
        [&] {
            torch::NoGradGuard worker_no_grad;  // grad mode is per thread
            torch::Tensor means = actor_->forward(flat_obs).reshape({B, m, act_dim()});
            weights =
                truncated_weights(log_prob(means, actions) - old_log_prob, traj.mask, options_.b());
        },
        [&] {
            torch::NoGradGuard worker_no_grad;
            values = critic_->forward(flat_obs).reshape({B, m});
            last_values = critic_->forward(last_next_obs);
        });
    torch::Tensor next_values = torch::zeros_like(values);
    if (m > 1) next_values.narrow(1, 0, m - 1).copy_(values.narrow(1, 1, m - 1));
    next_values.scatter_(1, last.unsqueeze(1), last_values);
    torch::Tensor d = td_coefficient(rewards, values * traj.mask, next_values * traj.mask,
                                     terminated * traj.mask, weights, options_.gamma());
    return {d, weights};
}

Metrics AcerAgent::gradient_step() {
    const int64_t B = off_policy_options().batch_size();
    const int64_t m = sample_max_length(options_.lambda(), sampling_rng());
    const ReplayIndex start = UniformSampler::sample(replay(), B, sampling_rng());
    const Trajectories traj = trajectory_windows(replay(), start.row, start.env, m);
    const Targets t = targets(traj);
    const TransitionBatch first = UniformSampler::transitions(replay(), start);
    const torch::Tensor &obs0 = first.obs, &action0 = first.action;

    torch::Tensor mean0, actor_loss, v0, critic_loss, actor_grad, critic_grad;
    update_pool_->in_parallel(
        [&] {
            // Actor: -log pi(a_0|s_0) d + the bound penalty on A(s_0).
            mean0 = actor_->forward(obs0);
            actor_loss =
                (-log_prob(mean0, action0) * t.d + options_.bound_penalty() * bound_penalty(mean0))
                    .mean();
            actor_optimizer_->zero_grad();
            actor_loss.backward();
            actor_optimizer_->step();
            actor_grad = gradient_norm(actor_->parameters());
        },
        [&] {
            // Critic: -V(s_0) d, a semi-gradient step towards the weighted multi-step target.
            v0 = critic_->forward(obs0).squeeze(1);
            critic_loss = (-v0 * t.d).mean();
            critic_optimizer_->zero_grad();
            critic_loss.backward();
            critic_optimizer_->step();
            critic_grad = gradient_norm(critic_->parameters());
        });

    TensorMetrics out;
    out.add("loss/actor", actor_loss);
    out.add("loss/critic", critic_loss);
    out.add("train/d_abs_mean", t.d.abs().mean());
    out.add("train/value_mean", v0.mean());
    out.add("train/trajectory_length", traj.length.to(torch::kFloat64).mean());
    out.add("train/weight_first_mean", t.weights.select(1, 0).mean());
    // Mean |A(s)|: above 1 the env's clipping hides the policy's drift from the return.
    out.add("train/policy_mean_abs", mean0.detach().abs().mean());
    out.add("grad/actor_norm", actor_grad);
    out.add("grad/critic_norm", critic_grad);
    return out.read();
}

// ---------------------------------------------------------------------------------------------
// Checkpoints: networks and optimisers (the base saves replay, streams, counters)
// ---------------------------------------------------------------------------------------------

void AcerAgent::learner_state(StateArchive& state) {
    state.module("actor", *actor_);
    state.module("critic", *critic_);
    state.optimizer("optimizer/actor", *actor_optimizer_);
    state.optimizer("optimizer/critic", *critic_optimizer_);
    state.part("noise/", *noise_);
}

ACERAC_REGISTER_AGENT("acer", AcerAgent, AcerOptions,
                      "Actor-Critic with Experience Replay (Wawrzynski 2009)");

}  // namespace acerac::acer
