#include "envs/classic/pendulum.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/scene.h"

namespace acerac::envs {

double normalize_angle(double theta) {
    // Gymnasium: ((x + pi) % (2 pi)) - pi with Python's floored modulo.
    const double two_pi = 2.0 * M_PI;
    double m = std::fmod(theta + M_PI, two_pi);
    if (m < 0) m += two_pi;
    return m - M_PI;
}

Pendulum::Pendulum(const EnvOptions& options) {
    if (options.time_scale != 1) {
        throw std::invalid_argument("Pendulum has no time scale (got --time-scale " +
                                    std::to_string(options.time_scale) + ")");
    }
    spec_.name = "Pendulum";
    spec_.obs_dim = 3;
    spec_.act_dim = 1;
    spec_.action_low = {-kMaxTorque};
    spec_.action_high = {kMaxTorque};
    spec_.max_episode_steps = kMaxEpisodeSteps;
    spec_.control_dt = kDt;
    spec_.reward_terms = {"angle_cost", "velocity_cost", "torque_cost"};
}

double Pendulum::uniform(double low, double high) {
    // 53 random bits → [0, 1): the same numbers on every platform for a given seed.
    double unit = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    return low + (high - low) * unit;
}

void Pendulum::do_reset(std::optional<uint64_t> seed, float* obs) {
    if (seed) rng_.seed(*seed);
    theta_ = uniform(-M_PI, M_PI);
    theta_dot_ = uniform(-1.0, 1.0);
    write_obs(obs);
}

StepOutcome Pendulum::do_step(const double* action, float* obs, double* reward_terms) {
    const double u = std::clamp(action[0], -kMaxTorque, kMaxTorque);
    const double th = normalize_angle(theta_);
    const double angle_cost = th * th;
    const double velocity_cost = 0.1 * theta_dot_ * theta_dot_;
    const double torque_cost = 0.001 * u * u;

    // Semi-implicit Euler exactly as Pendulum-v1: velocity first, clipped, then angle.
    double new_theta_dot = theta_dot_ + (3.0 * kGravity / (2.0 * kLength) * std::sin(theta_) +
                                         3.0 / (kMass * kLength * kLength) * u) *
                                            kDt;
    new_theta_dot = std::clamp(new_theta_dot, -kMaxSpeed, kMaxSpeed);
    theta_ = theta_ + new_theta_dot * kDt;
    theta_dot_ = new_theta_dot;

    write_obs(obs);
    if (reward_terms) {
        reward_terms[0] = -angle_cost;
        reward_terms[1] = -velocity_cost;
        reward_terms[2] = -torque_cost;
    }
    StepOutcome out;
    out.reward = -(angle_cost + velocity_cost + torque_cost);
    out.terminated = false;  // the pendulum never reaches a terminal state
    return out;
}

bool Pendulum::do_save_state(std::string& bytes) const {
    std::ostringstream out;
    out.precision(17);
    out << "pendulum1 " << theta_ << " " << theta_dot_ << " " << rng_;
    bytes += out.str();
    return true;
}

bool Pendulum::do_load_state(const std::string& bytes) {
    std::istringstream in(bytes);
    std::string magic;
    double theta, theta_dot;
    std::mt19937_64 rng;
    in >> magic >> theta >> theta_dot >> rng;
    if (!in || magic != "pendulum1") throw std::runtime_error("malformed Pendulum state");
    theta_ = theta;
    theta_dot_ = theta_dot;
    rng_ = rng;
    return true;
}

bool Pendulum::describe_scene(Scene& scene) const {
    // Positive theta turns the rod counter-clockwise as seen from the camera (-y looking at +y,
    // x to the right), as Gymnasium draws it; the capsule's local z is the rod.
    const double c = std::cos(theta_), s = std::sin(theta_);
    SceneShape rod;
    rod.kind = ShapeKind::kCapsule;
    rod.radius = 0.1 * kLength;
    rod.half_length = 0.5 * kLength;
    rod.colour = {0.8f, 0.3f, 0.3f};
    rod.position = {{-0.5 * kLength * s, 0.0, 0.5 * kLength * c}};
    rod.rotation = {{c, 0, -s, 0, 1, 0, s, 0, c}};  // rotation about y by -theta
    SceneShape pivot;
    pivot.kind = ShapeKind::kSphere;
    pivot.radius = 0.05 * kLength;
    pivot.position = {{0.0, -0.2 * kLength, 0.0}};  // in front of the rod
    pivot.colour = {0.1f, 0.1f, 0.1f};
    pivot.part = 1;
    scene.view = Scene::View::kPlanar;
    scene.shapes.assign({rod, pivot});
    scene.focus = {{0, 0, 0}};
    scene.planar_half_extent = 1.3 * kLength;
    return true;
}

void Pendulum::write_obs(float* obs) const {
    obs[0] = static_cast<float>(std::cos(theta_));
    obs[1] = static_cast<float>(std::sin(theta_));
    obs[2] = static_cast<float>(theta_dot_);
}

ACERAC_REGISTER_ENV((EnvEntry{"Pendulum",
                              {"Pendulum-v1"},
                              "classic swing-up (Gymnasium Pendulum-v1)",
                              [](const EnvOptions& o) { return std::make_unique<Pendulum>(o); }}));

}  // namespace acerac::envs
