#include "acerac/core/agent/off_policy.h"

#include <torch/torch.h>

#include <limits>

#include "acerac/core/base/memory_budget.h"
#include "acerac/core/base/stop_signals.h"

namespace acerac {

namespace {

int64_t column_capacity(const OffPolicyOptions& options, int num_envs) {
    options.validate();
    // At least buffer_size in all (written so that a huge value cannot overflow).
    return options.buffer_size() / num_envs + (options.buffer_size() % num_envs != 0);
}

}  // namespace

OffPolicyAgent::OffPolicyAgent(const AgentContext& context, const OffPolicyOptions& options,
                               double discount, std::vector<ReplayField> extra_fields)
    : LearningAgent(context, options.normalization(), discount, std::move(extra_fields)),
      options_(options),
      replay_(column_capacity(options, context.num_envs), context.num_envs, stored_fields(),
              "--buffer-size " + std::to_string(options.buffer_size()) + ": the replay") {
    // A minibatch gathers batch_size stored transitions at least (activations come on top).
    // An update takes gradient_steps per env: that product must be a count.
    if (options.gradient_steps() >
        std::numeric_limits<int64_t>::max() / context.num_envs / options.train_every()) {
        throw std::invalid_argument("--gradient-steps " + std::to_string(options.gradient_steps()) +
                                    " x --train-every " + std::to_string(options.train_every()) +
                                    " x --num-envs " + std::to_string(context.num_envs) +
                                    " gradient steps per update is beyond int64");
    }
    const double row = ReplayStorage::transition_bytes(stored_fields());
    require_memory(static_cast<double>(options.batch_size()) * row,
                   "--batch-size " + std::to_string(options.batch_size()) + ": a minibatch",
                   "at least " + std::to_string(options.batch_size()) + " x " + format_bytes(row));
    const Normalizer& normalizer = this->normalizer();
    if (normalizer.normalizes_obs()) {
        auto obs = [&normalizer](const torch::Tensor& raw) { return normalizer.obs(raw); };
        replay_.set_view("obs", obs);
        replay_.set_view("next_obs", obs);
    }
    if (normalizer.normalizes_reward()) {
        replay_.set_view(
            "reward", [&normalizer](const torch::Tensor& raw) { return normalizer.reward(raw); });
    }
}

void OffPolicyAgent::observe(const StepBatch& batch) {
    if (normalizer().normalizes_reward()) {
        mutable_normalizer().observe_rewards(batch.reward,
                                             torch::logical_or(batch.terminated, batch.truncated));
    }
    replay_.add(take_row(batch));  // raw: read() normalises
}

bool OffPolicyAgent::ready_to_update() const {
    const int64_t vector_steps = env_steps() / num_envs();
    return env_steps() >= options_.learning_starts() && replay_.size() > 0 &&
           vector_steps % options_.train_every() == 0;
}

Metrics OffPolicyAgent::update() {
    const int64_t steps = options_.gradient_steps() * options_.train_every() * num_envs();
    MetricsMean mean;
    for (int64_t k = 0; k < steps; ++k) {
        check_stop_now();  // a stop that cannot wait ends a long update here
        mean.add(gradient_step());
        ++gradient_steps_done_;
    }
    return mean.mean();
}

void OffPolicyAgent::buffer_state(StateArchive& state) {
    state.part("replay/", replay_);
    state.counter("counters/gradient_steps", gradient_steps_done_);
}

torch::Tensor OffPolicyAgent::uniform_actions(int64_t n) {
    return torch::rand({n, act_dim()}, exploration_rng(), torch::kFloat32) * 2.0 - 1.0;
}

}  // namespace acerac
