// Actions clipped to the env's bounds before it steps (RLlib's clip_actions, SB3's on-policy
// collection): the env, and so its reward, sees the clipped action. The locomotion envs clip the
// torque themselves but charge their electricity and stall costs on the action as given, so the
// difference is in the reward only (docs/envs.md#action-clipping). The agent still stores the
// action it sent.
#pragma once

#include <memory>
#include <vector>

#include "acerac/core/env/env_wrapper.h"

namespace acerac {

class ClipActionEnv : public EnvWrapper {
  public:
    explicit ClipActionEnv(std::unique_ptr<Env> inner);

  protected:
    StepOutcome do_step(const double* action, float* obs, double* reward_terms) override;

  private:
    std::vector<double> clipped_;  // one action's room, reused every step
};

}  // namespace acerac
