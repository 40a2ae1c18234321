#include "acerac/core/env/action_clip.h"

#include <algorithm>

namespace acerac {

ClipActionEnv::ClipActionEnv(std::unique_ptr<Env> inner)
    : EnvWrapper(std::move(inner)), clipped_(spec().act_dim) {}

StepOutcome ClipActionEnv::do_step(const double* action, float* obs, double* reward_terms) {
    const EnvSpec& s = spec();
    for (int j = 0; j < s.act_dim; ++j) {
        clipped_[j] = std::clamp(action[j], s.action_low[j], s.action_high[j]);
    }
    return inner().step(clipped_.data(), obs, reward_terms);
}

}  // namespace acerac
