// An env around another (Gymnasium's Wrapper): everything is forwarded to the inner env, and a
// wrapper overrides only what it changes. The inner env counts its own steps and applies its own
// time limit; the wrapper's counter follows it step for step.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "acerac/core/env/env.h"

namespace acerac {

class EnvWrapper : public Env {
  public:
    explicit EnvWrapper(std::unique_ptr<Env> inner) : inner_(std::move(inner)) {}

    const EnvSpec& spec() const override { return inner_->spec(); }
    std::vector<std::string> joint_names() const override { return inner_->joint_names(); }
    bool describe_scene(Scene& scene) const override { return inner_->describe_scene(scene); }

  protected:
    Env& inner() { return *inner_; }
    const Env& inner() const { return *inner_; }

    void do_reset(std::optional<uint64_t> seed, float* obs) override { inner_->reset(seed, obs); }
    StepOutcome do_step(const double* action, float* obs, double* reward_terms) override {
        return inner_->step(action, obs, reward_terms);
    }
    bool do_save_state(std::string& bytes) const override {
        std::string inner;
        if (!inner_->save_state(inner)) return false;
        bytes += inner;
        return true;
    }
    bool do_load_state(const std::string& bytes) override { return inner_->load_state(bytes); }
    bool do_reset_to_joint_positions(const std::vector<double>& qpos, float* obs) override {
        return inner_->reset_to_joint_positions(qpos, obs);
    }

  private:
    std::unique_ptr<Env> inner_;
};

}  // namespace acerac
