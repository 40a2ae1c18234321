// TD3, top to bottom as CleanRL's td3_continuous_action.py: options, networks, acting, the
// target, the losses and one gradient step, checkpoints. Equation numbers refer to Fujimoto, van
// Hoof and Meger 2018 (arXiv 1802.09477); "Algorithm 1" is that paper's pseudocode.
#include "baselines/td3/td3.h"

#include <torch/torch.h>

#include <stdexcept>
#include <utility>

#include "acerac/core/agent/option_checks.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/base/strings.h"

namespace acerac::td3 {

// ---------------------------------------------------------------------------------------------
// Networks: a deterministic actor tanh(MLP(s)) and twin critics Q(s, a) (TwinQ), LibTorch's
// default initialisation as SB3 and Fujimoto's code (PyTorch defaults).
// ---------------------------------------------------------------------------------------------

torch::Tensor policy(Mlp& actor, const torch::Tensor& obs) {
    return torch::tanh(actor->forward(obs));
}

Td3Agent::Td3Agent(const AgentContext& context, const Td3Options& options)
    : OffPolicyAgent(context, option_checks::validated(options).off_policy(), options.gamma()),
      options_(options),
      noise_(make_noise(options_.noise(), context, exploration_rng())) {
    auto actor_net = [&] {
        return Mlp(mlp_options(obs_dim(), act_dim(), options_.network(), 0.0));
    };
    actor_ = actor_net();
    critics_ = std::make_unique<TwinQ>(obs_dim(), act_dim(), options_.network());
    // Algorithm 1: the targets start as copies (theta' <- theta, phi' <- phi) and learn only by
    // Polyak averaging, so they need no gradients.
    actor_target_ = actor_net();
    init_target(*actor_target_, *actor_);

    const auto adam = torch::optim::AdamOptions(options_.lr());
    actor_optimizer_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), adam);
    critic_optimizer_ = std::make_unique<torch::optim::Adam>(critics_->parameters(), adam);
    last_actor_loss_ = torch::zeros({});
    last_actor_grad_ = torch::zeros({}, torch::kFloat64);
}

// theta' <- tau * theta + (1 - tau) * theta' for the actor and both critics (Algorithm 1).
void Td3Agent::polyak_update(double tau) {
    soft_update(*actor_target_, *actor_, tau);
    critics_->soft_update(tau);
}

// ---------------------------------------------------------------------------------------------
// Acting: a = clip(pi(s) + xi, -1, 1) (Algorithm 1, "select action with exploration noise"), xi
// from the noise process, i.i.d. N(0, noise_std^2) by default. The clip keeps the stored action the
// one the env executes, which is what Q(s, a) must be learned for (TD3 needs no density of the
// behaviour policy).
// ---------------------------------------------------------------------------------------------

torch::Tensor Td3Agent::select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                      ActMode mode) {
    torch::NoGradGuard no_grad;
    const torch::Tensor x = obs.to(torch::kFloat32);
    if (mode == ActMode::kDeterministic) return policy(actor_, x);
    if (options_.uniform_warmup() && warming_up()) return uniform_actions(x.size(0));
    const torch::Tensor mean = policy(actor_, x);
    // White by default: the same draws as randn(0, σ²) from this stream.
    return (mean + noise_->sample(episode_start)).clamp(-1.0, 1.0);
}

// ---------------------------------------------------------------------------------------------
// The critic target: target policy smoothing (eq. (14)) and clipped double Q-learning (eq. (10))
// ---------------------------------------------------------------------------------------------

torch::Tensor target_policy_noise(at::IntArrayRef sizes, double std, double clip,
                                  torch::Generator& generator) {
    return (std * torch::randn(sizes, generator, torch::kFloat32)).clamp(-clip, clip);
}

torch::Tensor clipped_double_q_target(const torch::Tensor& reward, const torch::Tensor& terminated,
                                      const torch::Tensor& next_q1, const torch::Tensor& next_q2,
                                      double gamma) {
    return reward + gamma * (1.0 - terminated) * torch::min(next_q1, next_q2);
}

torch::Tensor Td3Agent::critic_target(const torch::Tensor& reward, const torch::Tensor& next_obs,
                                      const torch::Tensor& terminated,
                                      torch::Generator& generator) {
    torch::NoGradGuard no_grad;
    const torch::Tensor target_mean = policy(actor_target_, next_obs);
    // a~ = clip(pi'(s') + eps, -1, 1), eps ~ clip(N(0, sigma~^2), -c, c): the value of a small
    // neighbourhood of the target action, so the actor cannot exploit a narrow peak of Q.
    const torch::Tensor noise = target_policy_noise(
        target_mean.sizes(), options_.target_noise_std(), options_.target_noise_clip(), generator);
    const torch::Tensor next_action = (target_mean + noise).clamp(-1.0, 1.0);
    const TwinValues next_q = critics_->target(next_obs, next_action);
    return clipped_double_q_target(reward, terminated, next_q.q1, next_q.q2, options_.gamma());
}

// ---------------------------------------------------------------------------------------------
// One gradient step: both critics every step; the actor and the targets every policy_delay-th
// ---------------------------------------------------------------------------------------------

Metrics Td3Agent::gradient_step() {
    const ReplayIndex index =
        UniformSampler::sample(replay(), off_policy_options().batch_size(), sampling_rng());
    const TransitionBatch batch = UniformSampler::transitions(replay(), index);
    const torch::Tensor &obs = batch.obs, &action = batch.action;

    // Critics (Algorithm 1): minimise sum_i mean (y - Q_i(s, a))^2 against the one target y.
    const torch::Tensor y =
        critic_target(batch.reward, batch.next_obs, batch.terminated, sampling_rng());
    const TwinValues q = critics_->online(obs, action);
    const torch::Tensor critic_loss = (q.q1 - y).pow(2).mean() + (q.q2 - y).pow(2).mean();
    critic_optimizer_->zero_grad();
    critic_loss.backward();
    critic_optimizer_->step();
    const torch::Tensor critic_grad = gradient_norm(critic_optimizer_->param_groups()[0].params());

    // Delayed policy updates (section 5.2): with this step counted from 1, every policy_delay-th
    // step moves the actor along the deterministic policy gradient of Q1 (eq. (1)), then every
    // target by Polyak averaging.
    if ((gradient_steps_done() + 1) % options_.policy_delay() == 0) {
        critics_->set_q1_requires_grad(false);  // the actor's pass only
        const torch::Tensor actor_loss = -critics_->q1(obs, policy(actor_, obs)).mean();
        actor_optimizer_->zero_grad();
        actor_loss.backward();
        actor_optimizer_->step();
        critics_->set_q1_requires_grad(true);
        last_actor_loss_ = actor_loss.detach();
        last_actor_grad_ = gradient_norm(actor_->parameters());
        polyak_update(options_.tau());
    }

    TensorMetrics m;
    m.add("loss/critic", critic_loss);
    m.add("loss/actor", last_actor_loss_);
    m.add("train/q_mean", q.q1.mean());
    m.add("train/target_mean", y.mean());
    m.add("grad/actor_norm", last_actor_grad_);  // of the last delayed actor step
    m.add("grad/critic_norm", critic_grad);
    return m.read();
}

// ---------------------------------------------------------------------------------------------
// Checkpoints: networks, targets, optimisers (the base saves replay, streams, counters)
// ---------------------------------------------------------------------------------------------

void Td3Agent::learner_state(StateArchive& state) {
    state.module("actor", *actor_);
    state.module("actor_target", *actor_target_);
    critics_->state(state, /*read_bare_mlp_keys=*/true);  // TD3 0.2 had bare MLPs
    state.optimizer("optimizer/actor", *actor_optimizer_);
    state.optimizer("optimizer/critic", *critic_optimizer_);
    state.tensor("last_actor_loss", last_actor_loss_);
    // Absent from checkpoints written before TD3 reported it: then 0 until the next actor step.
    state.optional_tensor("last_actor_grad_norm", last_actor_grad_);
    if (!last_actor_grad_.defined()) last_actor_grad_ = torch::zeros({}, torch::kFloat64);
    state.part("noise/", *noise_);
}

ACERAC_REGISTER_AGENT("td3", Td3Agent, Td3Options,
                      "Twin Delayed DDPG (Fujimoto, van Hoof and Meger 2018)");

}  // namespace acerac::td3
