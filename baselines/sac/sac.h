// Soft Actor-Critic (Haarnoja et al. 2018, "Soft Actor-Critic Algorithms and Applications",
// arXiv 1812.05905): twin soft Q networks with Polyak-averaged targets, a tanh-squashed Gaussian
// policy and an automatically tuned entropy temperature. Defaults are the ACERAC paper's appendix
// table "SAC hyperparameters"; per-env values live in baselines/sac/configs/<Env>.ini. The
// algorithm is docs/baselines.md#sac.
#pragma once

#include <torch/arg.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/optim/adam.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/agent/mlp.h"
#include "acerac/core/agent/off_policy.h"
#include "acerac/core/agent/twin_q.h"
#include "acerac/core/base/thread_pool.h"
#include "acerac/core/noise/gsde.h"
#include "acerac/core/noise/noise.h"

namespace acerac::sac {

// Paper values are the appendix table's; per-env ones are in the config files.
struct SacOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(double, gamma, 0.99, "discount factor (paper: 0.99)", kDiscount, Rule::unit());
    ACERAC_OPTION(double, lr, 3e-4,
                  "Adam step-size of actor and critics, and of the temperature unless --alpha-lr "
                  "is set (paper: 3e-4, Hopper 1e-4)",
                  kNone, Rule::positive());
    ACERAC_OPTION(double, alpha_lr, 0.0,
                  "Adam step-size of the entropy temperature's log alpha (RLlib: "
                  "entropy_learning_rate 3e-4; 0 = the same as --lr)",
                  kNone, Rule::non_negative_finite());
    ACERAC_OPTION(int64_t, lr_decay_steps, 0,
                  "env steps over which every step-size (actor, critics, temperature) decays "
                  "linearly to 0, as SB3's lin_ schedules (0 = constant; the zoo's Hopper and "
                  "Walker2D: their 1e6 steps, whatever --steps is)",
                  kStepCount, Rule::at_least(0));
    // Paper: buffer 1e6, minibatch 256, 1 gradient step per env step; learning starts 1e4 for
    // Ant and HalfCheetah, 1e3 for the others (their config files).
    ACERAC_OPTION_GROUP(OffPolicyOptions, off_policy, OffPolicyOptions().learning_starts(10'000));
    ACERAC_OPTION(double, tau, 0.005,
                  "target network smoothing coefficient per gradient step (paper: 0.005)", kNone,
                  Rule::rate());
    ACERAC_OPTION(int64_t, target_update_interval, 1,
                  "gradient steps between target updates (paper: 1)", kNone, Rule::at_least(1));
    ACERAC_OPTION(double, reward_scale, 1.0,
                  "rewards are multiplied by this in the Q target (paper: Ant 1, HalfCheetah 0.1, "
                  "Hopper and Walker2D 30)",
                  kNone, Rule::positive());
    // Haarnoja et al.: ReLU hidden layers of 256, 256 (the paper's appendix).
    ACERAC_OPTION_GROUP(NetworkOptions, network, NetworkOptions().activation("relu"));
    ACERAC_OPTION(double, init_alpha, 1.0, "initial entropy temperature alpha", kNone,
                  Rule::positive());
    ACERAC_OPTION(bool, auto_alpha, true, "tune alpha towards the target entropy (eq. 18)", kNone,
                  Rule::any());
    ACERAC_OPTION(double, target_entropy_per_dim, -1.0,
                  "target entropy per action dimension (Haarnoja: -1, i.e. -dim(A))", kNone,
                  Rule::finite());
    ACERAC_OPTION(bool, uniform_warmup, true,
                  "act uniformly at random until learning starts (else sample the initial policy)",
                  kNone, Rule::any());
    ACERAC_OPTION(bool, bootstrap_at_termination, false,
                  "bootstrap the Q target after terminated steps too, as if none ended the MDP "
                  "(RLlib's no_done_at_end in the paper's SAC runs of Ant, HalfCheetah and "
                  "Walker2D; default false: terminations do not bootstrap, docs/glossary.md)",
                  kNone, Rule::any());
    ACERAC_OPTION(std::string, update_order, "critics-first",
                  "critics-first (SB3, CleanRL: the actor's loss reads the critics just updated) "
                  "or simultaneous (RLlib, Haarnoja's code: every loss from the step's starting "
                  "parameters; only this order uses --update-threads 2, actor beside critics)",
                  kNone, Rule::one_of({"critics-first", "simultaneous"}));
    // The ε of the reparameterised action at acting time (white: the paper's SAC). Unit variance:
    // the policy's learned std scales it. As pink-noise-rl, the update keeps white ε and white
    // log-probabilities (docs/noise.md#sac).
    ACERAC_OPTION_GROUP(
        NoiseOptions, noise,
        NoiseOptions().unit_std(true).allows_gsde(true).sde_log_std_init(-3.0).noise_help(
            "exploration noise of the action's epsilon at acting time: white, "
            "ar1, ou, pink or colored (unit variance, scaled by the policy's "
            "std); the update is unchanged (white epsilon and log-probabilities, "
            "docs/noise.md#sac); or gsde, state-dependent exploration through the "
            "actor's features, in acting and update alike (docs/noise.md#gsde)"));
    ACERAC_OPTIONS_END;

    bool simultaneous() const { return update_order_ == "simultaneous"; }
};

// A tanh-squashed Gaussian sample a = tanh(u), u = mean + exp(log_std) * noise, with its
// log-density log pi(a|s) (summed over action dimensions, shape [B]).
struct SquashedSample {
    torch::Tensor action;    // [B, d] in (-1, 1)
    torch::Tensor log_prob;  // [B]
};

// Haarnoja et al. 2018b, appendix C: log pi(a) = log N(u; mean, std) -
// sum_i log(1 - tanh(u_i)^2), with the correction written as 2 (log 2 - u - softplus(-2u)),
// which stays finite where tanh(u) rounds to +-1.
torch::Tensor squashed_gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                         const torch::Tensor& pre_tanh);
SquashedSample squashed_gaussian_sample(const torch::Tensor& mean, const torch::Tensor& log_std,
                                        const torch::Tensor& noise);

// Soft Bellman target (eqs. 3 and 5, with the minimum of two target critics):
// y = scale * r + gamma * (1 - terminated) * (min(Q1', Q2') - alpha * log pi(a'|s')).
// Truncated steps are not terminated, so they bootstrap.
torch::Tensor soft_q_target(const torch::Tensor& reward, const torch::Tensor& terminated,
                            const torch::Tensor& next_q1, const torch::Tensor& next_q2,
                            const torch::Tensor& next_log_prob, double alpha, double gamma,
                            double reward_scale);

// Policy objective (eq. 7): E[alpha * log pi(a|s) - min(Q1, Q2)(s, a)], a reparameterised.
torch::Tensor actor_loss(const torch::Tensor& log_prob, const torch::Tensor& q1,
                         const torch::Tensor& q2, double alpha);

// Temperature objective (eq. 18) in log alpha: E[-log_alpha * (log pi + target_entropy)].
torch::Tensor alpha_loss(const torch::Tensor& log_alpha, const torch::Tensor& log_prob,
                         double target_entropy);

// Gaussian policy head: MLP → (mean, log_std), log_std clamped to [-20, 2] (Haarnoja's code)
// so the variance can neither vanish nor explode early in training. With --noise gsde the MLP
// outputs the mean only, and its last hidden layer is gSDE's z(s) (docs/noise.md#gsde).
class ActorImpl : public torch::nn::Module {
  public:
    ActorImpl(int obs_dim, int act_dim, const SacOptions& options);
    std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& obs);
    // gSDE: the mean, clipped to [-2, 2] as SB3's clip_mean, and the features.
    MlpOutput forward_sde(const torch::Tensor& obs);
    int64_t feature_dim() const { return mlp_->feature_dim(); }

  private:
    Mlp mlp_{nullptr};
    int act_dim_;
};
TORCH_MODULE(Actor);

class SacAgent : public OffPolicyAgent {
  public:
    SacAgent(const AgentContext& context, const SacOptions& options);

    // For tests.
    Actor& actor() { return actor_; }
    QNetwork& q1() { return critics_->q1_network(); }
    QNetwork& q1_target() { return critics_->q1_target_network(); }
    QNetwork& q2_target() { return critics_->q2_target_network(); }
    double alpha() const;
    torch::Tensor& log_alpha() { return log_alpha_; }
    StateDependentNoise* gsde() { return sde_.get(); }  // null unless --noise gsde
    const GsdeActing* gsde_acting() const { return sde_acting_.get(); }
    // The soft Bellman target of eq. 5 for a minibatch, with next actions drawn by `generator`
    // (`terminated` is ignored with bootstrap_at_termination).
    torch::Tensor critic_target(const torch::Tensor& reward, const torch::Tensor& next_obs,
                                const torch::Tensor& terminated, torch::Generator& generator);

  private:
    torch::Tensor select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                ActMode mode) override;
    // One step's minibatch and the standard normal draws of its two reparameterised samples.
    struct Minibatch : TransitionBatch {
        torch::Tensor next_noise;  // ε of a' ~ pi(.|s') in the target
        torch::Tensor pi_noise;    // ε of a ~ pi(.|s) in the actor's loss
        torch::Tensor theta;       // gSDE: the step's exploration matrix [1, F, A], for both
    };
    // pi's reparameterised sample at obs: mean + std · ε (white ε), or with gSDE mean + θᵀz(s).
    SquashedSample policy_sample(const torch::Tensor& obs, const torch::Tensor& noise,
                                 const torch::Tensor& theta);
    struct CriticResult {
        torch::Tensor loss, q1, grad_norm;
    };
    struct ActorResult {
        torch::Tensor loss, log_prob, alpha_loss, grad_norm;
    };
    torch::Tensor critic_target(const Minibatch& batch);
    // The target's two parts: a' ~ pi(.|s') (from the actor's weights), then y (from the target
    // critics' weights and the temperature `alpha` of the step's start).
    SquashedSample next_action(const Minibatch& batch);
    torch::Tensor critic_target(const Minibatch& batch, const SquashedSample& next, double alpha);
    // The critics' loss, backward and Adam step. `target` is called after the critics' forward
    // passes; `before_step` runs between backward and step.
    CriticResult critic_half(const Minibatch& batch, const std::function<torch::Tensor()>& target,
                             const std::function<void()>& before_step);
    // The actor's loss, backward and Adam step, then the temperature's. `after_backward` runs
    // once the critics' weights are free; the step may follow at once, since a' was drawn
    // before and the target reads alpha as a number.
    ActorResult actor_half(const Minibatch& batch, double alpha,
                           const std::function<void()>& after_backward);
    // The actor's Adam step, then the temperature's loss and step on the same log-probabilities.
    void actor_step(ActorResult& actor);
    // The step-sizes of this gradient step, with lr_decay_steps (SB3: one schedule for all).
    void schedule_step_sizes();

    Metrics gradient_step() override;
    void learner_state(StateArchive& state) override;

    SacOptions options_;
    double target_entropy_;

    Actor actor_{nullptr};
    std::unique_ptr<TwinQ> critics_;  // built after the actor (the global generator's order)
    torch::Tensor log_alpha_;
    std::unique_ptr<torch::optim::Adam> actor_optimizer_, q_optimizer_, alpha_optimizer_;
    std::unique_ptr<NoiseProcess> noise_;  // acting-time ε, from the exploration stream (not gSDE)
    std::unique_ptr<StateDependentNoise> sde_;  // --noise gsde: log σ, trained with the actor
    std::unique_ptr<GsdeActing> sde_acting_;    // the envs' exploration matrices
    std::vector<torch::Tensor> actor_params_;   // the actor's weights, and log σ with gSDE
    std::unique_ptr<ThreadPool> update_pool_;   // actor and critics of a simultaneous step
};

}  // namespace acerac::sac
