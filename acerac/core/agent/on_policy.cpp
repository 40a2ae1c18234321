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
                             std::vector<ReplayField> extra_fields)
    : LearningAgent(context, std::move(extra_fields)),
      rows_(rows_per_rollout(options, context.num_envs)),
      rollout_(empty_rollout()) {}

ReplayStorage OnPolicyAgent::empty_rollout() const {
    return ReplayStorage(rows_, num_envs(), stored_fields(),
                         "--horizon " + std::to_string(rows_ * num_envs()) + ": the rollout");
}

void OnPolicyAgent::observe(const StepBatch& batch) { rollout_.add(take_row(batch)); }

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
