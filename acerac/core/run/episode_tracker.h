// The training (behaviour-policy) episodes as they happen: each env's actions in its running
// episode, and for every episode that ends its return, length, how it ended and the smoothness of
// its actions. progress.csv reports the returns, results.csv the smoothness.
#pragma once

#include <cstdint>
#include <vector>

#include "acerac/core/env/vec_env.h"
#include "acerac/core/run/smoothness.h"

namespace acerac {

struct EndedEpisode {
    double episode_return = 0;
    int64_t length = 0;
    bool terminated = false;  // reached a terminal state; false: truncated by the time limit
};

// Everything an EpisodeTracker carries from step to step (what a checkpoint saves).
struct EpisodeTrackerState {
    std::vector<std::vector<float>> running_actions;  // per env, [t * act_dim + j] (normalised)
    std::vector<EndedEpisode> ended;                  // since the last take_ended()
    std::vector<double> smoothness_raw;  // SmoothnessAccumulator::raw() since take_smoothness()
};

class EpisodeTracker {
  public:
    EpisodeTracker(int num_envs, int act_dim, double control_dt, double smoothness_cutoff_hz);

    // One step of the training envs: records the actions and the episodes that ended in it.
    void observe(const StepBatch& batch);
    // The episodes ended since the previous call, oldest first (for a progress row).
    std::vector<EndedEpisode> take_ended();
    // Length-weighted mean smoothness of the episodes ended since the previous call (NaN fields
    // when none did), for an evaluation row.
    SmoothnessStats take_smoothness();

    EpisodeTrackerState state() const;
    // Throws std::invalid_argument when the state is for another number of envs.
    void set_state(const EpisodeTrackerState& state);
    int num_envs() const { return static_cast<int>(running_.size()); }

  private:
    int act_dim_;
    double control_dt_, cutoff_hz_;
    std::vector<std::vector<float>> running_;
    std::vector<EndedEpisode> ended_;
    SmoothnessAccumulator smoothness_;
};

}  // namespace acerac
