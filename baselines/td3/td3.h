// Twin Delayed DDPG (Fujimoto, van Hoof and Meger 2018, "Addressing Function Approximation Error
// in Actor-Critic Methods", ICML, arXiv 1802.09477): a deterministic tanh actor explored with
// Gaussian noise, twin critics whose smaller target value is the bootstrap (clipped double
// Q-learning), clipped noise on the target action (target policy smoothing), and an actor and
// targets that move once every `policy_delay` critic steps. Defaults are rl-baselines3-zoo's tuned
// PyBullet settings (hyperparams/td3.yml, the same for HalfCheetah-, Ant-, Hopper- and
// Walker2DBulletEnv-v0) and, where the zoo sets nothing, SB3 1.x's TD3 defaults; the maths and
// the sources are docs/baselines.md#td3.
#pragma once

#include <torch/arg.h>
#include <torch/optim/adam.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/agent/mlp.h"
#include "acerac/core/agent/off_policy.h"
#include "acerac/core/agent/twin_q.h"
#include "acerac/core/noise/noise.h"

namespace acerac::td3 {

struct Td3Options {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(double, gamma, 0.98, "discount factor (zoo: 0.98)", kDiscount, Rule::unit());
    ACERAC_OPTION(double, lr, 1e-3, "Adam step-size of the actor and of the critics (zoo: 1e-3)",
                  kNone, Rule::positive());
    // zoo: buffer_size 200000, learning_starts 10000; batch_size unset, i.e. SB3 1.x's 100 (the
    // version behind the zoo's published PyBullet scores; SB3 2.0 made it 256). The zoo trains
    // once per episode with as many gradient steps as env steps (train_freq [1, "episode"],
    // gradient_steps -1); here the same number of steps runs one per env step.
    ACERAC_OPTION_GROUP(
        OffPolicyOptions, off_policy,
        OffPolicyOptions().buffer_size(200'000).batch_size(100).learning_starts(10'000));
    ACERAC_OPTION(double, tau, 0.005,
                  "Polyak coefficient of the target networks per policy update (SB3: 0.005)", kNone,
                  Rule::rate());
    ACERAC_OPTION(int64_t, policy_delay, 2,
                  "critic gradient steps per actor and target update (paper: d = 2)", kNone,
                  Rule::at_least(1));
    ACERAC_OPTION(double, target_noise_std, 0.2,
                  "std of the smoothing noise on the target action (paper: 0.2)", kNone,
                  Rule::non_negative());
    ACERAC_OPTION(double, target_noise_clip, 0.5,
                  "the smoothing noise is clipped to [-this, this] (paper: 0.5)", kNone,
                  Rule::non_negative());
    // zoo: net_arch 400, 300; SB3 and the paper: ReLU.
    ACERAC_OPTION_GROUP(NetworkOptions, network,
                        NetworkOptions().hidden({400, 300}).activation("relu"));
    ACERAC_OPTION(bool, uniform_warmup, true,
                  "act uniformly at random until learning starts (else the noisy initial policy)",
                  kNone, Rule::any());
    // Additive exploration noise on the deterministic action; zoo: noise_type normal, noise_std
    // 0.1 (white). Any process of docs/noise.md may replace it: TD3 needs no behaviour density.
    ACERAC_OPTION_GROUP(
        NoiseOptions, noise,
        NoiseOptions()
            .noise_std(0.1)
            .gsde_refusal("cannot be gsde for TD3: its policy is deterministic (gSDE needs a "
                          "Gaussian policy on state features: --algo sac or ppo)")
            .noise_help("exploration noise added to the deterministic action: white (zoo), "
                        "ar1, ou, pink or colored (docs/noise.md); the update does not "
                        "depend on it"));
    ACERAC_OPTIONS_END;
};

// Target policy smoothing noise (eq. (14)): clip(N(0, std^2), -clip, clip), elementwise.
torch::Tensor target_policy_noise(at::IntArrayRef sizes, double std, double clip,
                                  torch::Generator& generator);

// Clipped double Q-learning target (eq. (10)), bootstrapping unless terminated:
// y = r + gamma * (1 - terminated) * min(Q1', Q2')(s', a~). Truncated steps bootstrap.
torch::Tensor clipped_double_q_target(const torch::Tensor& reward, const torch::Tensor& terminated,
                                      const torch::Tensor& next_q1, const torch::Tensor& next_q2,
                                      double gamma);

class Td3Agent : public OffPolicyAgent {
  public:
    Td3Agent(const AgentContext& context, const Td3Options& options);

    // The networks (for tests). The actor's output is pre-tanh; policy() squashes it.
    Mlp& actor() { return actor_; }
    Mlp& actor_target() { return actor_target_; }
    QNetwork& q1() { return critics_->q1_network(); }
    QNetwork& q1_target() { return critics_->q1_target_network(); }
    QNetwork& q2_target() { return critics_->q2_target_network(); }
    // The critic target of eqs. (10) and (14) for a minibatch, smoothing noise from `generator`.
    torch::Tensor critic_target(const torch::Tensor& reward, const torch::Tensor& next_obs,
                                const torch::Tensor& terminated, torch::Generator& generator);

  private:
    torch::Tensor select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                ActMode mode) override;
    Metrics gradient_step() override;
    void learner_state(StateArchive& state) override;
    void polyak_update(double tau);

    Td3Options options_;
    Mlp actor_{nullptr}, actor_target_{nullptr};
    std::unique_ptr<TwinQ> critics_;  // built after the actor (the global generator's order)
    std::unique_ptr<torch::optim::Adam> actor_optimizer_, critic_optimizer_;
    torch::Tensor last_actor_loss_;        // reported on the steps between policy updates
    torch::Tensor last_actor_grad_;        // its gradient norm, likewise
    std::unique_ptr<NoiseProcess> noise_;  // exploration, from the exploration stream
};

// pi(s) = tanh(actor(s)): the deterministic policy in the normalised box.
torch::Tensor policy(Mlp& actor, const torch::Tensor& obs);

}  // namespace acerac::td3
