// The remaining time as one more observation (Pardo et al. 2018, "Time Limits in Reinforcement
// Learning"; sb3-contrib's TimeFeatureWrapper, which rl-baselines3-zoo's PyBullet settings had
// until 2021): obs' = (obs, 1 - t / T), t the steps taken in the episode, T its time limit.
// The feature is 1 at a reset and 0 at a truncation, so a policy and its critics can tell how
// much of the episode is left (docs/envs.md#time-feature).
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "acerac/core/env/env_wrapper.h"

namespace acerac {

class TimeFeatureEnv : public EnvWrapper {
  public:
    explicit TimeFeatureEnv(std::unique_ptr<Env> inner);

    const EnvSpec& spec() const override { return spec_; }

  protected:
    void do_reset(std::optional<uint64_t> seed, float* obs) override;
    StepOutcome do_step(const double* action, float* obs, double* reward_terms) override;
    bool do_reset_to_joint_positions(const std::vector<double>& qpos, float* obs) override;

  private:
    void write_feature(float* obs) const;

    EnvSpec spec_;  // the inner env's, one observation more
};

}  // namespace acerac
