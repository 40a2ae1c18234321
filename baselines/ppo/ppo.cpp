// PPO-clip, top to bottom: options, networks, acting, the rollout buffer, GAE, the losses, the
// epoch loop with its KL early stop or adaptive KL penalty, checkpoints. Equation numbers refer to
// Schulman et al. 2017 (PPO) and 2016 (GAE).
#include "baselines/ppo/ppo.h"

#include <torch/torch.h>

#include <cmath>
#include <stdexcept>

#include "acerac/core/agent/option_checks.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/base/stop_signals.h"
#include "acerac/core/base/strings.h"

namespace acerac::ppo {

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

using option_checks::bad_flag;

void PpoOptions::check() const {
    if (batch_size_ > on_policy_.horizon()) {
        bad_flag("batch_size", std::to_string(batch_size_),
                 "must be <= --horizon " + std::to_string(on_policy_.horizon()));
    }
    if (kl_mode_ == "penalty" && !(target_kl_ > 0 && std::isfinite(target_kl_))) {
        bad_flag("target_kl", format_double(target_kl_),
                 "must be > 0 and finite with --kl-mode penalty");
    }
    parse_advantage_norm(advantage_norm_);
}

// ---------------------------------------------------------------------------------------------
// GAE and the losses
// ---------------------------------------------------------------------------------------------

torch::Tensor compute_gae(const torch::Tensor& rewards, const torch::Tensor& values,
                          const torch::Tensor& next_values, const torch::Tensor& terminated,
                          const torch::Tensor& ended, double gamma, double lambda) {
    // The backward recursion in double on plain loops: T small steps of [N] tensor ops would
    // cost far more than the arithmetic.
    auto as_double = [](const torch::Tensor& t) { return t.to(torch::kFloat64).contiguous(); };
    const torch::Tensor r = as_double(rewards), v = as_double(values), nv = as_double(next_values),
                        term = as_double(terminated), end = as_double(ended);
    if (r.dim() != 2 || v.sizes() != r.sizes() || nv.sizes() != r.sizes() ||
        term.sizes() != r.sizes() || end.sizes() != r.sizes()) {
        throw std::invalid_argument("compute_gae: all inputs must be [T, N] of one shape");
    }
    const int64_t T = r.size(0), N = r.size(1);
    torch::Tensor adv = torch::zeros({T, N}, torch::kFloat64);
    auto R = r.accessor<double, 2>(), V = v.accessor<double, 2>(), NV = nv.accessor<double, 2>(),
         TERM = term.accessor<double, 2>(), END = end.accessor<double, 2>();
    auto A = adv.accessor<double, 2>();
    for (int64_t n = 0; n < N; ++n) {
        double next_adv = 0.0;  // A_T: nothing is known past the horizon
        for (int64_t t = T - 1; t >= 0; --t) {
            const double delta = R[t][n] + gamma * (1.0 - TERM[t][n]) * NV[t][n] - V[t][n];
            next_adv = delta + gamma * lambda * (1.0 - END[t][n]) * next_adv;
            A[t][n] = next_adv;
        }
    }
    return adv.to(rewards.scalar_type());
}

torch::Tensor clipped_policy_loss(const torch::Tensor& ratio, const torch::Tensor& advantages,
                                  double clip) {
    torch::Tensor unclipped = ratio * advantages;
    torch::Tensor clipped = torch::clamp(ratio, 1.0 - clip, 1.0 + clip) * advantages;
    return -torch::min(unclipped, clipped).mean();
}

torch::Tensor clipped_value_loss(const torch::Tensor& values, const torch::Tensor& old_values,
                                 const torch::Tensor& returns, double clip) {
    if (clip <= 0.0) return (values - returns).pow(2).mean();  // off
    torch::Tensor clipped = old_values + torch::clamp(values - old_values, -clip, clip);
    return torch::max((values - returns).pow(2), (clipped - returns).pow(2)).mean();
}

torch::Tensor approx_kl(const torch::Tensor& log_ratio) {
    return (torch::exp(log_ratio) - 1.0 - log_ratio).mean();
}

torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                const torch::Tensor& action) {
    const double log_sqrt_2pi = 0.5 * std::log(2.0 * M_PI);
    torch::Tensor z = (action - mean) * torch::exp(-log_std);
    return (-0.5 * z.pow(2) - log_std - log_sqrt_2pi).sum(-1);
}

torch::Tensor gaussian_entropy(const torch::Tensor& log_std) {
    return (log_std + 0.5 * (1.0 + std::log(2.0 * M_PI))).sum(-1);
}

torch::Tensor gaussian_kl(const torch::Tensor& mean_p, const torch::Tensor& log_std_p,
                          const torch::Tensor& mean_q, const torch::Tensor& log_std_q) {
    torch::Tensor var_ratio = torch::exp(2.0 * (log_std_p - log_std_q));  // s_p^2 / s_q^2
    torch::Tensor mean_term = (mean_p - mean_q).pow(2) * torch::exp(-2.0 * log_std_q);
    return (log_std_q - log_std_p + 0.5 * (var_ratio + mean_term) - 0.5).sum(-1);
}

double adapt_kl_coeff(double coeff, double kl, double target) {
    if (kl > 2.0 * target) return coeff * 1.5;
    if (kl < 0.5 * target) return coeff * 0.5;
    return coeff;
}

AdvantageNorm parse_advantage_norm(const std::string& value) {
    if (value == "minibatch" || value == "true") return AdvantageNorm::kMinibatch;
    if (value == "batch") return AdvantageNorm::kBatch;
    if (value == "none" || value == "false") return AdvantageNorm::kNone;
    bad_flag("advantage_norm", "'" + value + "'", "must be minibatch, batch or none");
}

torch::Tensor standardize_minibatch(const torch::Tensor& advantages) {
    if (advantages.size(0) <= 1) return advantages;
    return (advantages - advantages.mean()) / (advantages.std() + 1e-8);
}

torch::Tensor standardize_batch(const torch::Tensor& advantages) {
    const double std = advantages.std(/*unbiased=*/false).item<double>();
    return (advantages - advantages.mean()) / std::max(std, 1e-4);
}

// ---------------------------------------------------------------------------------------------
// Agent: networks (RLlib's fully connected model: normc 1.0 hidden layers, 0.01 output layers,
// separate policy and value networks) and the log-std, free or output by the policy network
// ---------------------------------------------------------------------------------------------

namespace {

// Near-zero initial mean and value (output normc 0.01): no early bias. --init torch keeps
// LibTorch's own initialisation (SB3 with ortho_init=False).
MlpOptions network(int64_t in, int64_t out, const PpoOptions& options) {
    if (options.init() == "torch") return mlp_options(in, out, options.network(), 0.0);
    return mlp_options(in, out, options.network(), 1.0, 0.01);
}

}  // namespace

PpoAgent::PpoAgent(const AgentContext& context, const PpoOptions& options)
    : OnPolicyAgent(context, option_checks::validated(options).on_policy(), options.gamma()),
      options_(options),
      penalty_(options_.kl_mode() == "penalty"),
      state_log_std_(options_.log_std() == "state"),
      advantage_norm_(parse_advantage_norm(options_.advantage_norm())),
      kl_coeff_(options_.kl_coeff()),
      noise_(options_.noise().gsde() ? nullptr
                                     : make_noise(options_.noise(), context, exploration_rng())) {
    if (options_.noise().gsde() && state_log_std_) {
        throw std::invalid_argument(
            "--log-std state and --noise gsde both make the std depend on the state: use one "
            "(gSDE's std comes from its own log sigma; got --log-std state)");
    }
    // State-dependent: one output layer gives mean and log-std (both start near 0, normc 0.01).
    policy_ = Mlp(network(obs_dim(), state_log_std_ ? 2 * act_dim() : act_dim(), options_));
    value_ = Mlp(network(obs_dim(), 1, options_));
    std::vector<torch::Tensor> params = policy_->parameters();
    for (auto& p : value_->parameters()) params.push_back(p);
    if (options_.noise().gsde()) {
        // log σ per feature x action replaces the free log-std (docs/noise.md#gsde).
        sde_ = std::make_unique<StateDependentNoise>(policy_->feature_dim(), act_dim(),
                                                     options_.noise().gsde_settings());
        sde_acting_ = std::make_unique<GsdeActing>(num_envs(), options_.noise().sde_sample_freq());
        params.push_back(sde_->log_std());
    } else if (!state_log_std_) {
        log_std_ = torch::full({act_dim()}, options_.init_log_std()).set_requires_grad(true);
        params.push_back(log_std_);
    }
    optimizer_ = std::make_unique<torch::optim::Adam>(
        params, torch::optim::AdamOptions(options_.lr()).eps(options_.adam_eps()));
}

// ---------------------------------------------------------------------------------------------
// Acting: old log-probabilities and values are computed in one batch at update time (the policy
// does not change during a rollout), so acting costs one small forward pass.
// ---------------------------------------------------------------------------------------------

PpoAgent::Distribution PpoAgent::distribution(const torch::Tensor& obs) {
    if (sde_) {  // N(mean, Σ_i z_i² σ_ij²) per state
        const MlpOutput out = policy_->forward_with_features(obs);
        return {out.output, sde_->state_log_std(sde_->features(out.features))};
    }
    torch::Tensor out = policy_->forward(obs);
    if (!state_log_std_) return {out, log_std_};
    const int64_t d = act_dim();
    return {out.narrow(-1, 0, d), out.narrow(-1, d, d) + options_.init_log_std()};
}

torch::Tensor PpoAgent::select_action(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                      ActMode mode) {
    torch::NoGradGuard no_grad;
    if (sde_) {
        const MlpOutput out = policy_->forward_with_features(obs.to(torch::kFloat32));
        if (mode == ActMode::kDeterministic) return out.output.contiguous();
        // SB3: fresh matrices at each rollout's start, and every sde_sample_freq steps in it.
        const int64_t step = env_steps() / num_envs() % rollout_rows();
        sde_acting_->before_step(*sde_, step, step == 0, exploration_rng());
        return out.output + sde_acting_->noise(sde_->features(out.features));
    }
    const Distribution pi = distribution(obs.to(torch::kFloat32));
    if (mode == ActMode::kDeterministic) return pi.mean.contiguous();
    // Unclipped samples: the env clips, and the stored action keeps the density exact (for white
    // ε; a correlated ε makes the per-step Gaussian density the marginal one, docs/noise.md#ppo).
    return pi.mean + torch::exp(pi.log_std) * noise_->sample(episode_start);
}

// ---------------------------------------------------------------------------------------------
// Update: GAE over the rollout, then epochs of shuffled minibatches until the KL budget is spent
// ---------------------------------------------------------------------------------------------

Advantages PpoAgent::advantages(const ReplayStorage& rollout) {
    torch::NoGradGuard no_grad;
    const int64_t rows = rollout.size(), n = num_envs(), B = rows * n;
    const torch::Tensor terminated = rollout.field("terminated").narrow(0, 0, rows);
    const torch::Tensor ended =
        torch::logical_or(terminated, rollout.field("truncated").narrow(0, 0, rows));
    const torch::Tensor obs = rollout.field("obs").narrow(0, 0, rows).reshape({B, obs_dim()});
    const torch::Tensor next_obs =
        rollout.field("next_obs").narrow(0, 0, rows).reshape({B, obs_dim()});
    Advantages out;
    torch::Tensor values = value_->forward(obs).reshape({rows, n});
    // V(s'_t) for every step: equal to V(s_{t+1}) inside an episode, the bootstrap value of the
    // final observation at truncations, and the horizon's last bootstrap.
    torch::Tensor next_values = value_->forward(next_obs).reshape({rows, n});
    const torch::Tensor no_bootstrap = options_.bootstrap_at_truncation() ? terminated : ended;
    out.advantages =
        compute_gae(rollout.field("reward").narrow(0, 0, rows) * options_.reward_scale(), values,
                    next_values, no_bootstrap.to(torch::kFloat32), ended.to(torch::kFloat32),
                    options_.gamma(), options_.gae_lambda())
            .reshape({B});
    out.old_values = values.reshape({B});
    out.returns = out.advantages + out.old_values;
    return out;
}

// The rollout as the epochs read it: flat [T * N] rows, with what the rollout policy and value
// function said about them (fixed during the update).
struct PpoAgent::UpdateBatch {
    torch::Tensor obs, actions;
    torch::Tensor advantages, returns, old_values;
    // The rollout policy: log-densities for the ratios and, in penalty mode, its Gaussian for
    // KL(old || new) (old_log_std a copy: the free log-std is updated in place).
    torch::Tensor old_log_prob, old_mean, old_log_std;
    double clip = 0;  // this update's ratio clip (scheduled with clip_decay_steps)
};

// One minibatch's figures, summed into the update's metrics.
struct PpoAgent::MinibatchStats {
    double policy_loss = 0, value_loss = 0, clip_fraction = 0, mean_abs = 0, grad_norm = 0;
    double approx_kl = 0;  // of the minibatch before its step
    double kl = 0;         // penalty mode: the closed-form KL(old || new), before the step
};

PpoAgent::UpdateBatch PpoAgent::update_batch(const ReplayStorage& rollout) {
    const int64_t B = rollout_rows() * num_envs();
    UpdateBatch batch;
    batch.obs = rollout.field("obs").reshape({B, obs_dim()});
    batch.actions = rollout.field("action").reshape({B, act_dim()});
    const Advantages gae = advantages(rollout);
    batch.returns = gae.returns, batch.old_values = gae.old_values;
    // RLlib standardises the whole train batch once, before the epochs.
    batch.advantages = advantage_norm_ == AdvantageNorm::kBatch ? standardize_batch(gae.advantages)
                                                                : gae.advantages;
    torch::NoGradGuard no_grad;
    const Distribution old = distribution(batch.obs);
    batch.old_log_prob = gaussian_log_prob(old.mean, old.log_std, batch.actions);
    if (penalty_) batch.old_mean = old.mean, batch.old_log_std = old.log_std.clone();
    // SB3 evaluates its schedules once per update, after the rollout's steps are counted.
    batch.clip = linear_decay(options_.clip(), options_.clip_decay_steps());
    return batch;
}

PpoAgent::MinibatchStats PpoAgent::minibatch_step(const UpdateBatch& batch,
                                                  const torch::Tensor& idx, double kl_coeff) {
    MinibatchStats stats;
    const torch::Tensor mb_obs = batch.obs.index({idx});
    const Distribution pi = distribution(mb_obs);
    const torch::Tensor& mean = pi.mean;
    torch::Tensor log_prob = gaussian_log_prob(mean, pi.log_std, batch.actions.index({idx}));
    torch::Tensor log_ratio = log_prob - batch.old_log_prob.index({idx});
    stats.approx_kl = approx_kl(log_ratio.detach()).item<double>();
    torch::Tensor adv = batch.advantages.index({idx});
    if (advantage_norm_ == AdvantageNorm::kMinibatch) adv = standardize_minibatch(adv);
    torch::Tensor ratio = torch::exp(log_ratio);
    torch::Tensor policy_loss = clipped_policy_loss(ratio, adv, batch.clip);
    torch::Tensor value_loss =
        clipped_value_loss(value_->forward(mb_obs).squeeze(1), batch.old_values.index({idx}),
                           batch.returns.index({idx}), options_.vf_clip());
    // The same for every state with a free log-std, else averaged over the minibatch.
    torch::Tensor entropy =
        per_state_std() ? gaussian_entropy(pi.log_std).mean() : gaussian_entropy(log_std_);
    torch::Tensor loss =
        policy_loss + options_.vf_coef() * value_loss - options_.ent_coef() * entropy;
    if (penalty_) {
        // RLlib's penalty: the closed-form KL of the rollout policy to the current one, averaged
        // over the minibatch (its clipped surrogate stays as well).
        const torch::Tensor old_ls =
            per_state_std() ? batch.old_log_std.index({idx}) : batch.old_log_std;
        torch::Tensor kl =
            gaussian_kl(batch.old_mean.index({idx}), old_ls, mean, pi.log_std).mean();
        loss = loss + kl_coeff * kl;
        stats.kl = kl.item<double>();
    }
    optimizer_->zero_grad();
    loss.backward();
    // Before clipping: a non-finite gradient shows here by name (docs/training.md).
    stats.grad_norm = gradient_norm(optimizer_->param_groups()[0].params()).item<double>();
    if (options_.max_grad_norm() > 0) {
        torch::nn::utils::clip_grad_norm_(optimizer_->param_groups()[0].params(),
                                          options_.max_grad_norm());
    }
    optimizer_->step();

    stats.policy_loss = policy_loss.item<double>();
    stats.value_loss = value_loss.item<double>();
    stats.clip_fraction =
        ((ratio.detach() - 1.0).abs() > batch.clip).to(torch::kFloat32).mean().item<double>();
    stats.mean_abs = mean.detach().abs().mean().item<double>();
    return stats;
}

Metrics PpoAgent::learn_from_rollout(const ReplayStorage& rollout) {
    const int64_t B = rollout_rows() * num_envs();
    const UpdateBatch batch = update_batch(rollout);
    const double kl_coeff = kl_coeff_;  // this update's coefficient (adapted after it)

    MinibatchStats sum;
    double last_kl = 0, epoch_kl_sum = 0;
    int64_t minibatches = 0, epoch_minibatches = 0;
    bool stopped = false;
    for (int64_t epoch = 0; epoch < options_.epochs() && !stopped; ++epoch) {
        torch::Tensor perm =
            torch::randperm(B, sampling_rng(), torch::TensorOptions().dtype(torch::kInt64));
        epoch_kl_sum = 0, epoch_minibatches = 0;
        for (int64_t start = 0; start < B; start += options_.batch_size()) {
            check_stop_now();  // a stop that cannot wait ends a long update here
            const torch::Tensor idx =
                perm.narrow(0, start, std::min(options_.batch_size(), B - start));
            const MinibatchStats mb = minibatch_step(batch, idx, kl_coeff);
            last_kl = mb.approx_kl;
            if (penalty_) epoch_kl_sum += mb.kl, ++epoch_minibatches;
            sum.policy_loss += mb.policy_loss, sum.value_loss += mb.value_loss;
            sum.clip_fraction += mb.clip_fraction, sum.mean_abs += mb.mean_abs;
            sum.grad_norm += mb.grad_norm;
            ++minibatches;
        }
        // Early stop (the appendix's target KL), checked after each whole epoch as CleanRL does:
        // once the last minibatch's policy has drifted past the budget, no further epoch runs.
        // (Stopping at the first minibatch over 0.01 let only ~8 of 320 minibatches run per
        // rollout at the paper's settings: PPO then scored 60 on Hopper after 100k steps.)
        stopped = !penalty_ && options_.target_kl() > 0 && last_kl > options_.target_kl();
    }

    const double n = std::max<int64_t>(minibatches, 1);
    const double var_returns = batch.returns.var().item<double>();
    Metrics m;
    m.add("loss/policy", sum.policy_loss / n);
    m.add("loss/value", sum.value_loss / n);
    m.add("train/approx_kl", last_kl);
    if (penalty_) {
        // RLlib measures the KL as the mean over the last epoch's minibatches (each before its
        // step) and adapts the coefficient once per update with it.
        const double kl = epoch_kl_sum / std::max<int64_t>(epoch_minibatches, 1);
        kl_coeff_ = adapt_kl_coeff(kl_coeff_, kl, options_.target_kl());
        m.add("train/kl", kl);
        m.add("train/kl_coeff", kl_coeff);
    }
    m.add("train/clip_fraction", sum.clip_fraction / n);
    if (options_.clip_decay_steps() > 0) m.add("train/clip_range", batch.clip);
    m.add("train/minibatches", static_cast<double>(minibatches));
    if (per_state_std()) {
        torch::NoGradGuard no_grad;
        m.add("train/std_mean", torch::exp(distribution(batch.obs).log_std).mean().item<double>());
    } else {
        m.add("train/std_mean", torch::exp(log_std_).mean().item<double>());
    }
    // Mean |A(s)| over the minibatches: above 1 the env's clipping hides the policy's drift.
    m.add("train/policy_mean_abs", sum.mean_abs / n);
    m.add("grad/total_norm", sum.grad_norm / n);  // one optimiser over policy and value
    m.add("train/explained_variance",
          var_returns > 0
              ? 1.0 - (batch.returns - batch.old_values).var().item<double>() / var_returns
              : 0.0);
    return m;
}

// ---------------------------------------------------------------------------------------------
// Checkpoints: networks, log-std, optimiser, KL coefficient (the base saves the partial rollout,
// streams and counters)
// ---------------------------------------------------------------------------------------------

void PpoAgent::learner_state(StateArchive& state) {
    state.module("policy", *policy_);
    state.module("value", *value_);
    state.optimizer("optimizer", *optimizer_);
    if (sde_) {
        state.tensor("gsde/log_std", sde_->log_std());
        sde_acting_->state(state, "gsde/acting/", *sde_);
    } else if (!state_log_std_) {
        state.tensor("log_std", log_std_);
    }
    if (penalty_) {
        // The adaptive coefficient is learner state: a resumed run continues with its value.
        torch::Tensor coeff = torch::full({1}, kl_coeff_, torch::kFloat64);
        state.tensor("kl_coeff", coeff);
        kl_coeff_ = coeff.item<double>();
    }
    if (noise_) state.part("noise/", *noise_);
}

ACERAC_REGISTER_AGENT("ppo", PpoAgent, PpoOptions, "Proximal Policy Optimisation, clip variant");

}  // namespace acerac::ppo
