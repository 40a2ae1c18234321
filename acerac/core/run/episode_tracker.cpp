#include "acerac/core/run/episode_tracker.h"

#include <stdexcept>
#include <string>

namespace acerac {

EpisodeTracker::EpisodeTracker(int num_envs, int act_dim, double control_dt,
                               double smoothness_cutoff_hz)
    : act_dim_(act_dim),
      control_dt_(control_dt),
      cutoff_hz_(smoothness_cutoff_hz),
      running_(static_cast<size_t>(num_envs)) {}

void EpisodeTracker::observe(const StepBatch& batch) {
    auto act = batch.action.accessor<float, 2>();
    auto term = batch.terminated.accessor<bool, 1>();
    auto trunc = batch.truncated.accessor<bool, 1>();
    auto ep_return = batch.episode_return.accessor<double, 1>();
    auto ep_length = batch.episode_length.accessor<int64_t, 1>();
    for (int i = 0; i < num_envs(); ++i) {
        std::vector<float>& actions = running_[i];
        for (int j = 0; j < act_dim_; ++j) actions.push_back(act[i][j]);
        if (!term[i] && !trunc[i]) continue;
        ended_.push_back({ep_return[i], ep_length[i], static_cast<bool>(term[i])});
        smoothness_.add(action_smoothness(actions, act_dim_, control_dt_, cutoff_hz_),
                        static_cast<double>(ep_length[i]));
        actions.clear();
    }
}

std::vector<EndedEpisode> EpisodeTracker::take_ended() {
    std::vector<EndedEpisode> out;
    out.swap(ended_);
    return out;
}

SmoothnessStats EpisodeTracker::take_smoothness() {
    const SmoothnessStats s = smoothness_.mean();
    smoothness_.clear();
    return s;
}

EpisodeTrackerState EpisodeTracker::state() const { return {running_, ended_, smoothness_.raw()}; }

void EpisodeTracker::set_state(const EpisodeTrackerState& state) {
    if (state.running_actions.size() != running_.size()) {
        throw std::invalid_argument("episode tracker state for " +
                                    std::to_string(state.running_actions.size()) +
                                    " envs, this run has " + std::to_string(running_.size()));
    }
    running_ = state.running_actions;
    ended_ = state.ended;
    smoothness_.set_raw(state.smoothness_raw);
}

}  // namespace acerac
