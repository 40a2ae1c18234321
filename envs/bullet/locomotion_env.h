// PyBullet's WalkerBase locomotion envs (Hopper, Walker2D, HalfCheetah, Ant) on plain Bullet.
// The robot comes from its MJCF file; what differs between the envs is the LocomotionConfig.
#pragma once

#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "acerac/core/env/env.h"
#include "envs/bullet/bullet_world.h"

namespace acerac::envs::bullet {

struct LocomotionConfig {
    std::string name;         // env name, e.g. "Hopper"
    std::string pybullet_id;  // e.g. "HopperBulletEnv-v0"
    std::string robot_file;   // file name in robot_dir(), or a path containing '/'
    double power = 1.0;       // torque = power * power_coef * clip(a, -1, 1)
    double default_power_coef = 100.0;
    std::vector<std::pair<std::string, double>> power_coefs;  // per-joint overrides
    std::string torso = "torso";    // body whose pose and velocity the observation uses
    std::vector<std::string> feet;  // contact flags, in observation order
    // alive = +1 iff torso z > alive_min_z, |pitch| < alive_max_abs_pitch and none of the feet
    // listed (indices into `feet`, previous step's flags) touches the floor; else -1.
    double alive_min_z = -std::numeric_limits<double>::infinity();
    double alive_max_abs_pitch = std::numeric_limits<double>::infinity();
    std::vector<int> alive_forbidden_contacts;
    bool terminate_when_not_alive = true;
};

// The four PyBullet envs, in registration order.
const std::vector<LocomotionConfig>& locomotion_configs();
const LocomotionConfig& locomotion_config(const std::string& name);

class LocomotionEnv : public Env {
  public:
    static constexpr double kControlDt = 0.0165;  // PyBullet: 0.0165/4 s x frame_skip 4
    static constexpr int kSubsteps = 4;
    static constexpr int kEpisodeSteps = 1000;
    static constexpr double kObsClip = 5.0;

    LocomotionEnv(const LocomotionConfig& config, const EnvOptions& options = {});
    ~LocomotionEnv() override;

    const EnvSpec& spec() const override { return spec_; }
    std::vector<std::string> joint_names() const override { return joint_names_; }
    // Every collision shape of the robot at its current pose (bullet_scene.cpp).
    bool describe_scene(Scene& scene) const override;

    const BulletWorld& world() const { return *world_; }
    const LocomotionConfig& config() const { return config_; }
    // Stepping the physics alone (torques from `action`), for the benchmark.
    void physics_step(const double* action);
    // Diagnostics: save_state without the solver's contact manifolds (a load then leaves them
    // empty), to show that exact continuation needs them. Not for concurrent use on one env.
    bool save_state_without_contacts(std::string& bytes) const;

  protected:
    void do_reset(std::optional<uint64_t> seed, float* obs) override;
    StepOutcome do_step(const double* action, float* obs, double* reward_terms) override;
    bool do_reset_to_joint_positions(const std::vector<double>& qpos, float* obs) override;
    // State bytes: a header (magic, format version, env name, time scale, sizes), the env's own
    // fields (RNG, potential, previous feet contacts, first-reset flag, ...), then the physics
    // (BulletWorld::save_state).
    bool do_save_state(std::string& bytes) const override;
    bool do_load_state(const std::string& bytes) override;

  private:
    struct OrderedJoint {
        int link;
        double lower, upper;
        double max_torque;  // power * power_coef
    };

    void start_episode(const double* qpos, float* obs);
    void apply_torques(const double* action);
    // PyBullet's calc_state: writes the observation, updates the side products below.
    void calc_state(float* obs);
    void refresh_feet_contact();

    LocomotionConfig config_;
    EnvSpec spec_;
    int time_scale_ = 1;
    double dt_ = kControlDt;
    std::unique_ptr<BulletWorld> world_;
    std::vector<OrderedJoint> joints_;
    std::vector<int> joint_links_;
    std::vector<std::string> joint_names_;
    std::vector<int> feet_links_;
    std::vector<int> parts_;  // link indices (-1: base) in PyBullet's part-dictionary order
    int torso_link_ = -1;
    std::mt19937_64 rng_;
    bool floor_in_parts_ = false;  // false until the first reset is done (PyBullet quirk)
    mutable bool save_contacts_ = true;

    // State shared between calc_state and the reward, as in PyBullet's WalkerBase.
    std::vector<float> feet_contact_;
    std::vector<float> joint_speeds_;
    std::vector<double> noise_;
    std::vector<double> sum_buffer_;
    int joints_at_limit_ = 0;
    double initial_z_ = 0.0;
    bool initial_z_set_ = false;
    double walk_target_dist_ = 0.0;
    double pitch_ = 0.0;
    double potential_ = 0.0;
};

}  // namespace acerac::envs::bullet
