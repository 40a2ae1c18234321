// Pendulum swing-up with Gymnasium Pendulum-v1's dynamics, bounds, reward and 200-step limit.
#pragma once

#include <array>
#include <random>

#include "acerac/core/env/env.h"

namespace acerac::envs {

class Pendulum : public Env {
  public:
    // Gymnasium Pendulum-v1 constants.
    static constexpr double kGravity = 10.0;
    static constexpr double kMass = 1.0;
    static constexpr double kLength = 1.0;
    static constexpr double kDt = 0.05;
    static constexpr double kMaxSpeed = 8.0;
    static constexpr double kMaxTorque = 2.0;
    static constexpr int kMaxEpisodeSteps = 200;

    explicit Pendulum(const EnvOptions& options = {});

    const EnvSpec& spec() const override { return spec_; }
    // 2-D: the rod as a capsule from the pivot (origin) in the x-z plane, theta = 0 upright.
    bool describe_scene(Scene& scene) const override;

    // Physical state, exposed for tests.
    double theta() const { return theta_; }
    double theta_dot() const { return theta_dot_; }
    void set_state(double theta, double theta_dot) {
        theta_ = theta;
        theta_dot_ = theta_dot;
    }

  protected:
    void do_reset(std::optional<uint64_t> seed, float* obs) override;
    StepOutcome do_step(const double* action, float* obs, double* reward_terms) override;
    bool do_save_state(std::string& bytes) const override;
    bool do_load_state(const std::string& bytes) override;

  private:
    void write_obs(float* obs) const;
    double uniform(double low, double high);

    EnvSpec spec_;
    std::mt19937_64 rng_;
    double theta_ = 0.0;
    double theta_dot_ = 0.0;
};

// Wraps an angle into [-pi, pi).
double normalize_angle(double theta);

}  // namespace acerac::envs
