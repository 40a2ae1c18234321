#include "acerac/core/env/action_clip.h"

#include <algorithm>

namespace acerac {

ClipActionEnv::ClipActionEnv(std::unique_ptr<Env> inner)
    : inner_(std::move(inner)), clipped_(inner_->spec().act_dim) {}

void ClipActionEnv::do_reset(std::optional<uint64_t> seed, float* obs) { inner_->reset(seed, obs); }

StepOutcome ClipActionEnv::do_step(const double* action, float* obs, double* reward_terms) {
    const EnvSpec& s = inner_->spec();
    for (int j = 0; j < s.act_dim; ++j) {
        clipped_[j] = std::clamp(action[j], s.action_low[j], s.action_high[j]);
    }
    return inner_->step(clipped_.data(), obs, reward_terms);
}

bool ClipActionEnv::do_save_state(std::string& bytes) const {
    std::string inner;
    if (!inner_->save_state(inner)) return false;
    bytes += inner;
    return true;
}

bool ClipActionEnv::do_load_state(const std::string& bytes) { return inner_->load_state(bytes); }

bool ClipActionEnv::do_reset_to_joint_positions(const std::vector<double>& qpos, float* obs) {
    return inner_->reset_to_joint_positions(qpos, obs);
}

}  // namespace acerac
