// The plumbing every on-policy agent shares: a rollout of `horizon` environment steps (all envs
// together: horizon / N rows of N transitions), learning when it is full, then a fresh rollout;
// checkpoints hold the partial rollout, the random streams and the counters.
#pragma once

#include <torch/types.h>

#include <vector>

#include "acerac/core/agent/learning_agent.h"
#include "acerac/core/agent/normalization.h"
#include "acerac/core/agent/replay.h"

namespace acerac {

struct OnPolicyOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(int64_t, horizon, 2048,
                  "environment steps per update, all envs together (a multiple of --num-envs)",
                  kStepCount, Rule::at_least(1));
    // The rollout stores observations and rewards normalised, as the policy saw them.
    ACERAC_OPTION_GROUP(NormalizationOptions, normalization, NormalizationOptions());
    ACERAC_OPTIONS_END;
};

class OnPolicyAgent : public LearningAgent {
  public:
    void observe(const StepBatch& batch) final;
    bool ready_to_update() const final;  // the rollout is full
    Metrics update() final;              // learn_from_rollout(), then start a new rollout

    int64_t updates_done() const { return updates_done_; }

  protected:
    // discount: the algorithm's γ (for --normalize-reward).
    OnPolicyAgent(const AgentContext& context, const OnPolicyOptions& options, double discount,
                  std::vector<ReplayField> extra_fields = {});

    // The algorithm's learning from one full rollout: fields [rows, N, ...] in time order, with
    // observations and rewards as normalised when they were stored (if normalisation is on). The
    // algorithm also writes learner_state() (LearningAgent); the base checkpoints the rest.
    virtual Metrics learn_from_rollout(const ReplayStorage& rollout) = 0;

    int64_t rollout_rows() const { return rows_; }  // horizon / num_envs

  private:
    ReplayStorage empty_rollout() const;
    void buffer_state(StateArchive& state) final;

    int64_t rows_;
    ReplayStorage rollout_;
    int64_t updates_done_ = 0;
};

}  // namespace acerac
