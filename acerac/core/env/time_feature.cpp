#include "acerac/core/env/time_feature.h"

#include <stdexcept>

namespace acerac {

TimeFeatureEnv::TimeFeatureEnv(std::unique_ptr<Env> inner)
    : EnvWrapper(std::move(inner)), spec_(EnvWrapper::spec()) {
    if (spec_.max_episode_steps <= 0) {
        throw std::invalid_argument("--time-feature: env " + spec_.name +
                                    " has no time limit to measure the remaining time against");
    }
    ++spec_.obs_dim;
}

void TimeFeatureEnv::write_feature(float* obs) const {
    // The inner env counts the steps (its step() applies the time limit, so t <= T).
    obs[spec_.obs_dim - 1] = static_cast<float>(1.0 - static_cast<double>(inner().elapsed_steps()) /
                                                          spec_.max_episode_steps);
}

void TimeFeatureEnv::do_reset(std::optional<uint64_t> seed, float* obs) {
    EnvWrapper::do_reset(seed, obs);
    write_feature(obs);
}

StepOutcome TimeFeatureEnv::do_step(const double* action, float* obs, double* reward_terms) {
    const StepOutcome out = EnvWrapper::do_step(action, obs, reward_terms);
    write_feature(obs);
    return out;
}

bool TimeFeatureEnv::do_reset_to_joint_positions(const std::vector<double>& qpos, float* obs) {
    if (!EnvWrapper::do_reset_to_joint_positions(qpos, obs)) return false;
    write_feature(obs);
    return true;
}

}  // namespace acerac
