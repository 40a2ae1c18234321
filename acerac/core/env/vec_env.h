// N environments stepped as one batch into preallocated tensors.
//
// Actions: agents act in the normalised box [-1, 1]^d; the VecEnv maps each dimension linearly
// onto the env's [low, high] (identity for the Bullet envs, ×2 for Pendulum's torque), so noise
// scales, bound penalties and smoothness metrics mean the same everywhere. Envs clip themselves.
//
// Autoreset rule (SAME_STEP): when env i's episode ends (terminated or truncated) inside step(),
// the batch returned by that step carries the episode's true final observation in `next_obs`
// (so a truncated episode can be bootstrapped with V(final obs)), env i is reset in the same call,
// obs() then holds its new episode's first observation and episode_start()[i] is true.
// Seeding: reset(seed) seeds env i with seed + i; later autoresets continue each env's own
// generator, so a run is a pure function of the seed.
#pragma once

#include <torch/types.h>

#include <memory>
#include <vector>

#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/base/thread_pool.h"
#include "acerac/core/env/env.h"

namespace acerac {

// One batch of transitions (s_t, a_t, r_t, s_{t+1}). All tensors are [N, ...] and owned by the
// VecEnv: they are overwritten by the next step(), copy what must outlive it.
struct StepBatch {
    torch::Tensor obs;             // [N, obs_dim] float32, s_t (what the agent acted on)
    torch::Tensor action;          // [N, act_dim] float32, a_t as the agent sent it (normalised)
    torch::Tensor reward;          // [N] float32
    torch::Tensor next_obs;        // [N, obs_dim] float32, s_{t+1}; the true final obs at ends
    torch::Tensor terminated;      // [N] bool, s_{t+1} is terminal (V = 0)
    torch::Tensor truncated;       // [N] bool, cut by the time limit (bootstrap V(s_{t+1}))
    torch::Tensor episode_start;   // [N] bool, s_t is the first observation of its episode
    torch::Tensor reward_terms;    // [N, n_terms] float64, named by spec().reward_terms
    torch::Tensor episode_return;  // [N] float64, return of the episode that ended (else 0)
    torch::Tensor episode_length;  // [N] int64, length of the episode that ended (else 0)
};

class VecEnv {
  public:
    // All envs must share one spec. num_threads <= 1 steps serially on the calling thread.
    VecEnv(std::vector<std::unique_ptr<Env>> envs, int num_threads = 1);

    const EnvSpec& spec() const { return envs_.front()->spec(); }
    int num_envs() const { return static_cast<int>(envs_.size()); }
    int num_threads() const { return pool_.num_threads(); }
    // Whether the last step ran on the threads (else serially: the envs were cheaper than a
    // thread hand-off; results are the same either way).
    bool last_step_on_threads() const { return last_on_threads_; }

    // Resets every env (env i with seed + i).
    void reset(uint64_t seed);

    // Observations to act on now and which of them start an episode.
    const torch::Tensor& obs() const { return obs_; }
    const torch::Tensor& episode_start() const { return episode_start_; }

    // Steps every env with actions [N, act_dim] (normalised, any float dtype).
    const StepBatch& step(const torch::Tensor& actions);

    // The whole batch state (every env's state, current observations, episode statistics) for
    // checkpoints; throws std::runtime_error if an env cannot save its state.
    void save(TensorArchive& archive) const;
    void load(const TensorArchive& archive);

    // Normalised action → env units for dimension j.
    double to_env_action(int j, double normalised) const {
        return offset_[j] + scale_[j] * normalised;
    }

  private:
    std::vector<std::unique_ptr<Env>> envs_;
    ThreadPool pool_;
    std::vector<double> scale_, offset_;
    torch::Tensor obs_, episode_start_;
    StepBatch batch_;
    std::vector<double> running_return_;
    std::vector<long> running_length_;
    std::vector<std::vector<double>> env_actions_;  // per-env scratch, no allocation per step
    // Serial cost of one env step (ns), smoothed: a step whose envs all take less than a
    // thread hand-off runs serially, so threads never make a cheap env slower.
    static constexpr double kHandOffNs =
        20'000;  // waking the workers and joining them, with margin
    double step_ns_per_env_ = 0;
    bool measured_ = false;
    long steps_ = 0;
    bool last_on_threads_ = false;
};

// Builds n envs from the registry (same options for all).
std::unique_ptr<VecEnv> make_vec_env(const std::string& env_name, const EnvOptions& options,
                                     int num_envs, int num_threads);

}  // namespace acerac
