// toy: REINFORCE (Williams 1992) with a linear Gaussian policy and a mean-return baseline, the
// smallest learning algorithm an installed acerac trains out of tree (tests/install/).
#include <acerac/core/agent/agent.h>
#include <acerac/core/agent/on_policy.h>
#include <torch/torch.h>

#include <stdexcept>

namespace toy {

struct ToyOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION_GROUP(acerac::OnPolicyOptions, on_policy, acerac::OnPolicyOptions().horizon(200));
    ACERAC_OPTION(double, gamma, 0.95, "discount of the returns-to-go", kDiscount,
                  acerac::Rule::unit());
    ACERAC_OPTION(double, lr, 1e-3, "Adam step-size", kNone, acerac::Rule::positive());
    ACERAC_OPTION(double, noise_std, 0.5, "Gaussian exploration std, normalised action units",
                  kNone, acerac::Rule::positive());
    ACERAC_OPTIONS_END;
};

class ToyAgent : public acerac::OnPolicyAgent {
  public:
    ToyAgent(const acerac::AgentContext& context, const ToyOptions& options)
        : OnPolicyAgent(context, options.on_policy(), options.gamma()),
          options_(options),
          policy_(context.spec.obs_dim, context.spec.act_dim),
          optimizer_(policy_->parameters(), torch::optim::AdamOptions(options.lr())) {}

  private:
    // obs arrive normalised when --normalize-obs is on (the base's act() does it).
    torch::Tensor select_action(const torch::Tensor& obs, const torch::Tensor&,
                                acerac::ActMode mode) override {
        torch::NoGradGuard no_grad;
        const torch::Tensor mean = policy_->forward(obs);
        if (mode == acerac::ActMode::kDeterministic) return mean;
        return mean + options_.noise_std() * torch::randn(mean.sizes(), exploration_rng());
    }

    acerac::Metrics learn_from_rollout(const acerac::ReplayStorage& rollout) override {
        const int64_t rows = rollout_rows();
        // Returns-to-go per env column, cut at every episode end (no bootstrap: a toy).
        const torch::Tensor reward = rollout.field("reward").narrow(0, 0, rows);
        const torch::Tensor ended = rollout.field("terminated").narrow(0, 0, rows) |
                                    rollout.field("truncated").narrow(0, 0, rows);
        torch::Tensor returns = torch::zeros_like(reward);
        torch::Tensor next = torch::zeros({num_envs()});
        for (int64_t t = rows - 1; t >= 0; --t) {
            next = reward[t] + options_.gamma() * next * (~ended[t]).to(torch::kFloat32);
            returns[t] = next;
        }
        const torch::Tensor advantage = (returns - returns.mean()) / (returns.std() + 1e-8);
        const torch::Tensor obs = rollout.field("obs").narrow(0, 0, rows);
        const torch::Tensor action = rollout.field("action").narrow(0, 0, rows);
        const torch::Tensor mean = policy_->forward(obs);
        // log N(a; mean, std²) up to a constant, summed over action dimensions.
        const torch::Tensor log_prob =
            -((action - mean).pow(2)).sum(-1) / (2 * options_.noise_std() * options_.noise_std());
        const torch::Tensor loss = -(log_prob * advantage).mean();
        optimizer_.zero_grad();
        loss.backward();
        optimizer_.step();
        acerac::Metrics metrics;
        metrics.add("loss/policy", loss.item<double>());
        return metrics;
    }

    void learner_state(acerac::StateArchive& state) override {
        state.module("policy", *policy_);
        state.optimizer("optimizer", optimizer_);
    }

    ToyOptions options_;
    torch::nn::Linear policy_;
    torch::optim::Adam optimizer_;
};

ACERAC_REGISTER_AGENT("toy", ToyAgent, ToyOptions,
                      "REINFORCE with a linear policy (an out-of-tree example)");

}  // namespace toy
