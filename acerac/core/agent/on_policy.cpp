#include "acerac/core/agent/on_policy.h"

#include <torch/torch.h>

#include <stdexcept>

namespace acerac {

namespace {

int64_t rows_per_rollout(const OnPolicyOptions& options, int num_envs) {
    options.validate();
    if (options.horizon() % num_envs != 0) {
        throw std::invalid_argument("--horizon " + std::to_string(options.horizon()) +
                                    " must be a multiple of --num-envs " +
                                    std::to_string(num_envs));
    }
    return options.horizon() / num_envs;
}

}  // namespace

OnPolicyAgent::OnPolicyAgent(const AgentContext& context, const OnPolicyOptions& options,
                             double discount, std::vector<ReplayField> extra_fields)
    : LearningAgent(context, options.normalization(), discount, std::move(extra_fields)),
      rows_(rows_per_rollout(options, context.num_envs)),
      rollout_(empty_rollout()) {}

ReplayStorage OnPolicyAgent::empty_rollout() const {
    return ReplayStorage(rows_, num_envs(), stored_fields(),
                         "--horizon " + std::to_string(rows_ * num_envs()) + ": the rollout");
}

void OnPolicyAgent::observe(const StepBatch& batch) {
    Normalizer& normalizer = mutable_normalizer();
    if (!normalizer.normalizes_obs() && !normalizer.normalizes_reward()) {
        rollout_.add(take_row(batch));
        return;
    }
    // The statistics act() used for these observations are unchanged since: what is stored is
    // what the policy saw. The rewards are scaled after their return joined the statistics.
    normalizer.observe_rewards(batch.reward, torch::logical_or(batch.terminated, batch.truncated));
    StepBatch normalized = batch;
    normalized.obs = normalizer.obs(batch.obs);
    normalized.next_obs = normalizer.obs(batch.next_obs);
    normalized.reward = normalizer.reward(batch.reward);
    rollout_.add(take_row(normalized));
}

bool OnPolicyAgent::ready_to_update() const { return rollout_.size() == rows_; }

Metrics OnPolicyAgent::update() {
    Metrics m = learn_from_rollout(rollout_);
    rollout_ = empty_rollout();
    ++updates_done_;
    return m;
}

void OnPolicyAgent::buffer_state(StateArchive& state) {
    state.part("rollout/", rollout_);
    state.counter("counters/updates", updates_done_);
}

}  // namespace acerac
