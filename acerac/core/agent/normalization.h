// Observation and reward normalisation for every learning agent (SB3's VecNormalize, kept inside
// the agent so that the statistics live in its checkpoint): docs/normalization.md.
//   - observations: (o - mean) / sqrt(var + 1e-8), clipped to [-clip, clip], with the running
//     mean and variance of every observation the agent acted on in training;
//   - rewards: r / sqrt(var(G) + 1e-8), clipped likewise, with G_t = γ G_{t-1} + r_t the running
//     discounted return of each training env (reset when an episode ends) and var(G) its
//     running variance. Rewards are scaled, not centred: a constant shift would change the task.
// The statistics move only with training steps: evaluation never changes them.
#pragma once

#include <torch/types.h>

#include <cstdint>

#include "acerac/core/agent/options.h"
#include "acerac/core/archive/state_archive.h"

namespace acerac {

struct NormalizationOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(bool, normalize_obs, false,
                  "normalise observations by their running mean and variance over the training "
                  "steps (SB3's VecNormalize norm_obs; docs/normalization.md)",
                  kNone, Rule::any());
    ACERAC_OPTION(bool, normalize_reward, false,
                  "divide rewards by the running standard deviation of the discounted return "
                  "(with the agent's --gamma; SB3's norm_reward)",
                  kNone, Rule::any());
    ACERAC_OPTION(double, normalize_clip, 10.0,
                  "normalised observations and rewards are clipped to [-this, this] (SB3: 10)",
                  kNone, Rule::positive_finite());
    ACERAC_OPTIONS_END;
};

// Count, mean and sum of squared deviations (M2) of a stream of vectors, merged batch by batch
// with the parallel formula of Chan, Golub & LeVeque (1979); float64 throughout.
class RunningMoments {
  public:
    explicit RunningMoments(int64_t dim);  // dim values per sample

    // batch [n, dim] (or [n] when dim is 1): merges its n samples.
    void update(const torch::Tensor& batch);

    int64_t count() const { return count_; }
    const torch::Tensor& mean() const { return mean_; }  // [dim]; 0 before any sample
    torch::Tensor variance() const;                      // [dim] population variance; 1 before

    void state(StateArchive& state, const std::string& prefix);

  private:
    int64_t count_ = 0;
    torch::Tensor mean_, m2_;
};

class Normalizer {
  public:
    // discount: the agent's γ, for the return whose spread scales the rewards.
    Normalizer(const NormalizationOptions& options, int obs_dim, int num_envs, double discount);

    bool normalizes_obs() const { return options_.normalize_obs(); }
    bool normalizes_reward() const { return options_.normalize_reward(); }

    // Training observations [N, obs_dim] the agent is about to act on: they join the statistics.
    void observe_obs(const torch::Tensor& obs);
    // One training step's rewards [N] and episode ends (terminated or truncated) [N].
    void observe_rewards(const torch::Tensor& reward, const torch::Tensor& episode_ended);

    // With the current statistics (float32 out); the identity when that part is off.
    torch::Tensor obs(const torch::Tensor& obs) const;
    torch::Tensor reward(const torch::Tensor& reward) const;

    const RunningMoments& obs_moments() const { return obs_moments_; }
    const RunningMoments& return_moments() const { return return_moments_; }
    const torch::Tensor& running_return() const { return running_return_; }  // [N] float64

    // Only the parts that are on, so that runs without normalisation keep their checkpoints.
    void state(StateArchive& state);

  private:
    NormalizationOptions options_;
    double discount_;
    RunningMoments obs_moments_, return_moments_;
    torch::Tensor running_return_;
};

}  // namespace acerac
