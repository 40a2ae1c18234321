#include "envs/bullet/locomotion_env.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "envs/bullet/state_bytes.h"

namespace acerac::envs::bullet {
namespace {

// PyBullet's WalkerBase constants.
constexpr double kWalkTargetX = 1000.0;
constexpr double kWalkTargetY = 0.0;
constexpr double kElectricityCost = -2.0;
constexpr double kStallTorqueCost = -0.1;
constexpr double kJointsAtLimitCost = -0.1;

const char* const kRewardTerms[] = {"alive", "progress", "electricity_cost", "joints_at_limit_cost",
                                    "feet_collision_cost"};

// numpy's float64 sum (0 + pairwise_sum, 8 accumulators up to 128 elements), so means over the
// parts and joints round as in PyBullet's Python code.
double numpy_sum(const double* a, int n) {
    double res;
    if (n < 8) {
        res = 0.0;
        for (int i = 0; i < n; ++i) res += a[i];
    } else {
        double r[8];
        for (int j = 0; j < 8; ++j) r[j] = a[j];
        int i = 8;
        for (; i < n - (n % 8); i += 8) {
            for (int j = 0; j < 8; ++j) r[j] += a[i + j];
        }
        res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; ++i) res += a[i];
    }
    return 0.0 + res;
}

// pybullet.getEulerFromQuaternion (roll, pitch, yaw); its B3_PI is a float.
void euler_from_quaternion(const btQuaternion& q, double& roll, double& pitch, double& yaw) {
    const double x = q.x(), y = q.y(), z = q.z(), w = q.w();
    const double sqx = x * x, sqy = y * y, sqz = z * z, squ = w * w;
    const double sarg = -2 * (x * z - w * y);
    const double half_pi = 0.5 * static_cast<double>(3.14159265358979323846f);
    if (sarg <= -0.99999) {
        roll = 0;
        pitch = -half_pi;
        yaw = 2 * std::atan2(x, -y);
    } else if (sarg >= 0.99999) {
        roll = 0;
        pitch = half_pi;
        yaw = 2 * std::atan2(-x, y);
    } else {
        roll = std::atan2(2 * (y * z + w * x), squ - sqx - sqy + sqz);
        pitch = std::asin(sarg);
        yaw = std::atan2(2 * (x * y + w * z), squ + sqx - sqy - sqz);
    }
}

float clip_obs(float v) {
    const float c = static_cast<float>(LocomotionEnv::kObsClip);
    return std::min(std::max(v, -c), c);
}

bool starts_with(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

constexpr char kStateMagic[] = "acerac.bullet.locomotion";
constexpr uint32_t kStateVersion = 1;

std::string robot_path(const std::string& file) {
    if (file.find('/') != std::string::npos) return file;
    return robot_dir() + "/" + file;
}

}  // namespace

LocomotionEnv::LocomotionEnv(const LocomotionConfig& config, const EnvOptions& options)
    : config_(config) {
    if (options.time_scale < 1) {
        throw std::invalid_argument(config.name + ": time scale must be an integer >= 1 (got " +
                                    std::to_string(options.time_scale) + ")");
    }
    time_scale_ = options.time_scale;
    dt_ = kControlDt / time_scale_;
    world_ = std::make_unique<BulletWorld>(load_robot_file(robot_path(config.robot_file)));
    const RobotModel& model = world_->model();

    // PyBullet's ordered joints: every moving joint not named ignore* (the planar root).
    for (size_t i = 0; i < model.links.size(); ++i) {
        const LinkSpec& l = model.links[i];
        if (l.joint == JointType::kFixed || starts_with(l.joint_name, "ignore")) continue;
        if (!l.limited) {
            throw std::runtime_error(model.file + ": actuated joint \"" + l.joint_name +
                                     "\" must be limited (its range normalises the observation)");
        }
        double coef = config.default_power_coef;
        for (const auto& [name, value] : config.power_coefs) {
            if (name == l.joint_name) coef = value;
        }
        joints_.push_back({static_cast<int>(i), l.lower, l.upper, config.power * coef});
        joint_names_.push_back(l.joint_name);
        joint_links_.push_back(static_cast<int>(i));
    }
    for (const auto& [name, value] : config.power_coefs) {
        (void)value;
        if (std::find(joint_names_.begin(), joint_names_.end(), name) == joint_names_.end()) {
            throw std::runtime_error(config.name + ": power_coef for unknown joint \"" + name +
                                     "\"");
        }
    }
    for (const std::string& foot : config.feet) feet_links_.push_back(model.link_index(foot));
    for (int f : config.alive_forbidden_contacts) {
        if (f < 0 || f >= static_cast<int>(feet_links_.size())) {
            throw std::runtime_error(config.name + ": alive contact index out of range");
        }
    }
    torso_link_ = model.link_index(config.torso);

    // Part dictionary order: link 0, the "torso" entry (inserted while link 0 is read), then the
    // other links. The floor joins after the first reset.
    parts_.push_back(0);
    if (torso_link_ != 0) parts_.push_back(torso_link_);
    for (int i = 1; i < static_cast<int>(model.links.size()); ++i) {
        if (i != torso_link_) parts_.push_back(i);
    }

    const int n_act = static_cast<int>(joints_.size());
    const int n_feet = static_cast<int>(feet_links_.size());
    spec_.name = config.name;
    spec_.act_dim = n_act;
    spec_.obs_dim = 8 + 2 * n_act + n_feet;
    spec_.action_low.assign(n_act, -1.0);
    spec_.action_high.assign(n_act, 1.0);
    spec_.max_episode_steps = kEpisodeSteps * time_scale_;
    spec_.control_dt = dt_;
    spec_.reward_terms.assign(std::begin(kRewardTerms), std::end(kRewardTerms));

    feet_contact_.assign(n_feet, 0.0f);
    joint_speeds_.assign(n_act, 0.0f);
    noise_.assign(n_act, 0.0);
    sum_buffer_.assign(std::max<size_t>(parts_.size() + 1, n_act), 0.0);
}

LocomotionEnv::~LocomotionEnv() = default;

void LocomotionEnv::do_reset(std::optional<uint64_t> seed, float* obs) {
    if (seed) rng_.seed(*seed);
    for (double& q : noise_) {
        // 53 random bits -> [0, 1): the same noise on every platform for a seed. The draw
        // ignores the joint limits, as PyBullet's does.
        const double unit = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
        q = -0.1 + 0.2 * unit;
    }
    start_episode(noise_.data(), obs);
}

bool LocomotionEnv::do_reset_to_joint_positions(const std::vector<double>& qpos, float* obs) {
    if (qpos.size() != joints_.size()) {
        throw std::invalid_argument(config_.name + ": expected " + std::to_string(joints_.size()) +
                                    " joint positions, got " + std::to_string(qpos.size()));
    }
    for (double q : qpos) {
        if (!std::isfinite(q)) throw std::invalid_argument(config_.name + ": non-finite qpos");
    }
    start_episode(qpos.data(), obs);
    return true;
}

void LocomotionEnv::start_episode(const double* qpos, float* obs) {
    world_->reset_state(joint_links_, qpos);
    std::fill(feet_contact_.begin(), feet_contact_.end(), 0.0f);
    initial_z_set_ = false;
    calc_state(obs);
    potential_ = -walk_target_dist_ / dt_;
    // PyBullet adds the floor to the part dictionary only after its first reset has computed
    // the observation and potential: the first step after it gets a small progress jump
    // (Ant: obs_1 of that reset differs too). Kept so recordings of fresh envs match.
    floor_in_parts_ = true;
}

void LocomotionEnv::apply_torques(const double* action) {
    btMultiBody* robot = world_->robot();
    for (size_t i = 0; i < joints_.size(); ++i) {
        const double a = std::clamp(action[i], -1.0, 1.0);
        robot->addJointTorque(joints_[i].link, joints_[i].max_torque * a);
    }
}

void LocomotionEnv::physics_step(const double* action) {
    apply_torques(action);
    world_->step(dt_, kSubsteps);
}

StepOutcome LocomotionEnv::do_step(const double* action, float* obs, double* reward_terms) {
    const int n = static_cast<int>(joints_.size());
    for (int i = 0; i < n; ++i) {
        if (!std::isfinite(action[i])) {
            throw std::invalid_argument(config_.name + ": action " + std::to_string(i) +
                                        " is not finite");
        }
    }
    physics_step(action);
    calc_state(obs);

    // Alive test on the clipped float32 obs[0] + initial_z, and the previous step's contacts.
    const double z = static_cast<double>(obs[0]) + initial_z_;
    bool alive_ok = z > config_.alive_min_z && std::fabs(pitch_) < config_.alive_max_abs_pitch;
    for (int f : config_.alive_forbidden_contacts) {
        if (feet_contact_[f] != 0.0f) alive_ok = false;
    }
    const double alive = alive_ok ? 1.0 : -1.0;
    bool done = config_.terminate_when_not_alive && alive < 0;
    for (int i = 0; i < spec_.obs_dim; ++i) {
        if (!std::isfinite(obs[i])) done = true;
    }

    const double potential_old = potential_;
    potential_ = -walk_target_dist_ / dt_;
    const double progress = potential_ - potential_old;

    refresh_feet_contact();

    // Electricity uses the raw action and the float32 joint speeds.
    double* buf = sum_buffer_.data();
    for (int i = 0; i < n; ++i)
        buf[i] = std::fabs(action[i] * static_cast<double>(joint_speeds_[i]));
    double electricity = kElectricityCost * (numpy_sum(buf, n) / n);
    for (int i = 0; i < n; ++i) buf[i] = action[i] * action[i];
    electricity += kStallTorqueCost * (numpy_sum(buf, n) / n);
    const double joints_at_limit = kJointsAtLimitCost * joints_at_limit_;
    const double feet_collision = 0.0;  // commented out in PyBullet

    // Every term is divided by the time scale K so returns stay comparable across K (progress
    // already is a speed: its potential divides by the shortened dt).
    const double scale = 1.0 / time_scale_;
    const double terms[5] = {alive, progress, electricity, joints_at_limit, feet_collision};
    double reward = 0.0;
    for (double t : terms) reward += t;
    if (reward_terms) {
        for (int i = 0; i < 5; ++i) reward_terms[i] = terms[i] * scale;
    }
    StepOutcome out;
    out.reward = reward * scale;
    out.terminated = done;
    return out;
}

void LocomotionEnv::refresh_feet_contact() {
    for (size_t i = 0; i < feet_links_.size(); ++i) {
        feet_contact_[i] = world_->touches_floor(feet_links_[i]) ? 1.0f : 0.0f;
    }
}

void LocomotionEnv::calc_state(float* obs) {
    const btMultiBody* robot = world_->robot();
    const int n = static_cast<int>(joints_.size());
    joints_at_limit_ = 0;
    for (int i = 0; i < n; ++i) {
        const OrderedJoint& j = joints_[i];
        const double q = robot->getJointPos(j.link);
        const double qd = robot->getJointVel(j.link);
        const double mid = 0.5 * (j.lower + j.upper);
        const float rel = static_cast<float>(2 * (q - mid) / (j.upper - j.lower));
        const float speed = static_cast<float>(0.1 * qd);
        joint_speeds_[i] = speed;
        // numpy compares the float32 array with 0.99 in float32.
        if (std::fabs(rel) > 0.99f) ++joints_at_limit_;
        obs[8 + 2 * i] = clip_obs(rel);
        obs[8 + 2 * i + 1] = clip_obs(speed);
    }

    // Mean part position (helper links and, after the first reset, the floor at 0 included).
    const int n_parts = static_cast<int>(parts_.size());
    const int count = n_parts + (floor_in_parts_ ? 1 : 0);
    double* buf = sum_buffer_.data();
    for (int k = 0; k < n_parts; ++k) buf[k] = world_->link_position(parts_[k]).x();
    if (floor_in_parts_) buf[n_parts] = 0.0;
    const double mean_x = numpy_sum(buf, count) / count;
    for (int k = 0; k < n_parts; ++k) buf[k] = world_->link_position(parts_[k]).y();
    if (floor_in_parts_) buf[n_parts] = 0.0;
    const double mean_y = numpy_sum(buf, count) / count;

    const double z = world_->link_position(torso_link_).z();
    double roll, pitch, yaw;
    euler_from_quaternion(world_->link_orientation(torso_link_), roll, pitch, yaw);
    pitch_ = pitch;
    if (!initial_z_set_) {
        initial_z_ = z;
        initial_z_set_ = true;
    }
    const double dy = kWalkTargetY - mean_y;
    const double dx = kWalkTargetX - mean_x;
    const double theta = std::atan2(dy, dx);
    walk_target_dist_ = std::sqrt(dy * dy + dx * dx);
    const double angle_to_target = theta - yaw;

    const btVector3 v = world_->link_linear_velocity(torso_link_);
    const double c = std::cos(-yaw), s = std::sin(-yaw);
    const double vx = c * v.x() + (-s) * v.y() + 0 * v.z();
    const double vy = s * v.x() + c * v.y() + 0 * v.z();
    const double vz = 0 * v.x() + 0 * v.y() + 1 * v.z();

    const double more[8] = {z - initial_z_,
                            std::sin(angle_to_target),
                            std::cos(angle_to_target),
                            0.3 * vx,
                            0.3 * vy,
                            0.3 * vz,
                            roll,
                            pitch};
    for (int i = 0; i < 8; ++i) obs[i] = clip_obs(static_cast<float>(more[i]));
    float* feet = obs + 8 + 2 * n;
    for (size_t i = 0; i < feet_contact_.size(); ++i) feet[i] = feet_contact_[i];
}

bool LocomotionEnv::save_state_without_contacts(std::string& bytes) const {
    save_contacts_ = false;
    const bool ok = save_state(bytes);
    save_contacts_ = true;
    return ok;
}

bool LocomotionEnv::do_save_state(std::string& bytes) const {
    StateWriter out(bytes);
    out.put_string(kStateMagic);
    out.put(kStateVersion);
    out.put_string(config_.name);
    out.put(static_cast<int32_t>(time_scale_));
    out.put(static_cast<int32_t>(spec_.obs_dim));
    out.put(static_cast<int32_t>(spec_.act_dim));
    std::ostringstream rng_text;
    rng_text << rng_;
    out.put_string(rng_text.str());
    out.put(static_cast<uint8_t>(floor_in_parts_));
    out.put(static_cast<uint8_t>(initial_z_set_));
    out.put(initial_z_);
    out.put(potential_);
    out.put(walk_target_dist_);
    out.put(pitch_);
    out.put(static_cast<int32_t>(joints_at_limit_));
    for (float f : feet_contact_) out.put(f);
    for (float v : joint_speeds_) out.put(v);
    world_->save_state(out, save_contacts_);
    return true;
}

bool LocomotionEnv::do_load_state(const std::string& bytes) {
    StateReader in(bytes, config_.name + " state");
    if (in.get_string(64) != kStateMagic) in.fail("not a Bullet locomotion env state");
    const uint32_t version = in.get<uint32_t>();
    if (version != kStateVersion) in.fail("unsupported state version " + std::to_string(version));
    const std::string name = in.get_string(256);
    if (name != config_.name) in.fail("state of env \"" + name + "\", cannot load it here");
    const int time_scale = in.get<int32_t>();
    if (time_scale != time_scale_) {
        in.fail("state of time scale " + std::to_string(time_scale) + ", this env has " +
                std::to_string(time_scale_));
    }
    if (in.get<int32_t>() != spec_.obs_dim || in.get<int32_t>() != spec_.act_dim) {
        in.fail("observation or action size differs");
    }
    std::mt19937_64 rng;
    std::istringstream rng_text(in.get_string(1 << 16));
    rng_text >> rng;
    if (rng_text.fail()) in.fail("corrupt random generator state");
    const bool floor_in_parts = in.get_bool();
    const bool initial_z_set = in.get_bool();
    const double initial_z = in.get<double>();
    const double potential = in.get<double>();
    const double walk_target_dist = in.get<double>();
    const double pitch = in.get<double>();
    const int joints_at_limit = in.get_int(0, spec_.act_dim, "joints at limit");
    std::vector<float> feet(feet_contact_.size()), speeds(joint_speeds_.size());
    for (float& f : feet) f = in.get<float>();
    for (float& v : speeds) v = in.get<float>();
    world_->load_state(in);  // parses and checks the rest before changing anything

    rng_ = rng;
    floor_in_parts_ = floor_in_parts;
    initial_z_set_ = initial_z_set;
    initial_z_ = initial_z;
    potential_ = potential;
    walk_target_dist_ = walk_target_dist;
    pitch_ = pitch;
    joints_at_limit_ = joints_at_limit;
    feet_contact_ = feet;
    joint_speeds_ = speeds;
    return true;
}

}  // namespace acerac::envs::bullet
