// Uniform random actions in the (normalised) action box: runs the whole loop before any learner.
#pragma once

#include "acerac/core/agent/agent.h"

namespace acerac::random {

struct RandomOptions {  // none
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTIONS_END;
};

class RandomAgent : public Agent {
  public:
    RandomAgent(const AgentContext& context, const RandomOptions& options);
    torch::Tensor act(const torch::Tensor& obs, const torch::Tensor& episode_start,
                      ActMode mode) override;
    void observe(const StepBatch&) override {}
    bool ready_to_update() const override { return false; }
    Metrics update() override { return {}; }
    void save(TensorArchive& archive) const override;
    void load(const TensorArchive& archive) override;

  private:
    int act_dim_;
    uint64_t evaluation_seed_;    // keys the deterministic action, a function of the observation
    torch::Generator generator_;  // exploration stream
};

}  // namespace acerac::random
