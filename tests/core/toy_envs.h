// Small deterministic envs for contract tests.
#pragma once

#include <random>

#include "acerac/core/env/env.h"

namespace acerac::testing {

// obs = (steps taken, episode id, last action); terminates when steps == terminate_at (if > 0),
// time limit max_steps. reward = action[0] + steps.
class CountingEnv : public Env {
  public:
    CountingEnv(int max_steps, int terminate_at) : terminate_at_(terminate_at) {
        spec_.name = "Counting";
        spec_.obs_dim = 3;
        spec_.act_dim = 1;
        spec_.action_low = {-1};
        spec_.action_high = {1};
        spec_.max_episode_steps = max_steps;
        spec_.control_dt = 1;
    }
    const EnvSpec& spec() const override { return spec_; }
    int resets = 0;
    uint64_t last_seed = 0;

  protected:
    void do_reset(std::optional<uint64_t> seed, float* obs) override {
        if (seed) last_seed = *seed;
        ++resets;
        steps_ = 0;
        obs[0] = 0;
        obs[1] = static_cast<float>(resets);
        obs[2] = static_cast<float>(last_seed);
    }
    StepOutcome do_step(const double* action, float* obs, double*) override {
        ++steps_;
        obs[0] = static_cast<float>(steps_);
        obs[1] = static_cast<float>(resets);
        obs[2] = static_cast<float>(action[0]);
        StepOutcome out;
        out.reward = action[0] + steps_;
        out.terminated = terminate_at_ > 0 && steps_ == terminate_at_;
        return out;
    }

  private:
    EnvSpec spec_;
    int terminate_at_;
    int steps_ = 0;
};

}  // namespace acerac::testing
