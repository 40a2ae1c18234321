// Actions clipped to the env's bounds before it steps (RLlib's clip_actions, SB3's on-policy
// collection): the env, and so its reward, sees the clipped action. The locomotion envs clip the
// torque themselves but charge their electricity and stall costs on the action as given, so the
// difference is in the reward only (docs/envs.md#action-clipping). The agent still stores the
// action it sent.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "acerac/core/env/env.h"

namespace acerac {

class ClipActionEnv : public Env {
  public:
    explicit ClipActionEnv(std::unique_ptr<Env> inner);

    const EnvSpec& spec() const override { return inner_->spec(); }
    std::vector<std::string> joint_names() const override { return inner_->joint_names(); }
    bool describe_scene(Scene& scene) const override { return inner_->describe_scene(scene); }

  protected:
    void do_reset(std::optional<uint64_t> seed, float* obs) override;
    StepOutcome do_step(const double* action, float* obs, double* reward_terms) override;
    bool do_save_state(std::string& bytes) const override;
    bool do_load_state(const std::string& bytes) override;
    bool do_reset_to_joint_positions(const std::vector<double>& qpos, float* obs) override;

  private:
    std::unique_ptr<Env> inner_;
    std::vector<double> clipped_;  // one action's room, reused every step
};

}  // namespace acerac
