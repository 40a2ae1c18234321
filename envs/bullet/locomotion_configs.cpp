#include <stdexcept>

#include "envs/bullet/locomotion_env.h"

namespace acerac::envs::bullet {

// Per-env numbers from PyBullet's robot_locomotors.py (power, power_coef overrides, foot_list,
// alive_bonus) and gym_locomotion_envs.py (HalfCheetah is never done).
const std::vector<LocomotionConfig>& locomotion_configs() {
    static const std::vector<LocomotionConfig> configs = [] {
        std::vector<LocomotionConfig> c(4);
        c[0].name = "Hopper";
        c[0].pybullet_id = "HopperBulletEnv-v0";
        c[0].robot_file = "hopper.xml";
        c[0].power = 0.75;
        c[0].feet = {"foot"};
        c[0].alive_min_z = 0.8;
        c[0].alive_max_abs_pitch = 1.0;

        c[1].name = "Walker2D";
        c[1].pybullet_id = "Walker2DBulletEnv-v0";
        c[1].robot_file = "walker2d.xml";
        c[1].power = 0.40;
        c[1].power_coefs = {{"foot_joint", 30.0}, {"foot_left_joint", 30.0}};
        c[1].feet = {"foot", "foot_left"};
        c[1].alive_min_z = 0.8;
        c[1].alive_max_abs_pitch = 1.0;

        c[2].name = "HalfCheetah";
        c[2].pybullet_id = "HalfCheetahBulletEnv-v0";
        c[2].robot_file = "half_cheetah.xml";
        c[2].power = 0.90;
        c[2].power_coefs = {{"bthigh", 120.0}, {"bshin", 90.0}, {"bfoot", 60.0},
                            {"fthigh", 140.0}, {"fshin", 60.0}, {"ffoot", 30.0}};
        c[2].feet = {"ffoot", "fshin", "fthigh", "bfoot", "bshin", "bthigh"};
        c[2].alive_max_abs_pitch = 1.0;
        c[2].alive_forbidden_contacts = {1, 2, 4, 5};  // fshin, fthigh, bshin, bthigh
        c[2].terminate_when_not_alive = false;

        c[3].name = "Ant";
        c[3].pybullet_id = "AntBulletEnv-v0";
        c[3].robot_file = "ant.xml";
        c[3].power = 2.5;
        c[3].feet = {"front_left_foot", "front_right_foot", "left_back_foot", "right_back_foot"};
        c[3].alive_min_z = 0.26;
        return c;
    }();
    return configs;
}

const LocomotionConfig& locomotion_config(const std::string& name) {
    for (const LocomotionConfig& c : locomotion_configs()) {
        if (c.name == name || c.pybullet_id == name) return c;
    }
    throw std::invalid_argument("unknown locomotion env \"" + name +
                                "\" (Hopper, Walker2D, HalfCheetah, Ant)");
}

}  // namespace acerac::envs::bullet
