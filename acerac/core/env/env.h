// The environment interface. Environments are plain C++ (no LibTorch) so physics code compiles
// fast and can be tested on its own; the VecEnv turns them into batch tensors.
#pragma once

#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace acerac {

struct Scene;  // acerac/core/env/scene.h

// What an agent needs to know about an environment.
struct EnvSpec {
    std::string name;
    int obs_dim = 0;
    int act_dim = 0;
    std::vector<double> action_low;         // per action dimension, in the env's own units
    std::vector<double> action_high;        // per action dimension
    int max_episode_steps = 0;              // time limit; applied by Env::step, nowhere else
    double control_dt = 0.0;                // simulated seconds per step
    std::vector<std::string> reward_terms;  // names of the terms whose sum is the reward
};

// Outcome of one step. `terminated`: the MDP reached a terminal state (V = 0 after it).
// `truncated`: the episode was cut by the time limit (bootstrap V(final obs)).
struct StepOutcome {
    double reward = 0.0;
    bool terminated = false;
    bool truncated = false;
};

// One environment instance. Subclasses implement do_reset/do_step; the public reset/step add the
// time limit in this single place, so no env and no wrapper can apply it twice.
class Env {
  public:
    virtual ~Env() = default;

    virtual const EnvSpec& spec() const = 0;

    // Starts an episode and writes the observation into obs[0..obs_dim). With a seed, the env's
    // random generator is re-seeded first; without one it continues (like Gymnasium's reset()).
    void reset(std::optional<uint64_t> seed, float* obs) {
        elapsed_steps_ = 0;
        do_reset(seed, obs);
    }

    // Applies action[0..act_dim) (the env clips it to its bounds itself), writes the next
    // observation and, if reward_terms is not null, one value per spec().reward_terms.
    StepOutcome step(const double* action, float* obs, double* reward_terms = nullptr) {
        StepOutcome out = do_step(action, obs, reward_terms);
        ++elapsed_steps_;
        // A terminal state at the last step is terminated, not truncated (terminal wins).
        out.truncated = !out.terminated && elapsed_steps_ >= spec().max_episode_steps;
        return out;
    }

    int elapsed_steps() const { return elapsed_steps_; }

    // Everything later steps depend on (physics state including solver caches, RNG, counters),
    // so that a restored env continues bit-identically: checkpoints of interrupted runs use it.
    // Returns false when the env cannot do that.
    bool save_state(std::string& bytes) const {
        bytes.assign(reinterpret_cast<const char*>(&elapsed_steps_), sizeof elapsed_steps_);
        return do_save_state(bytes);
    }
    // Restores what save_state wrote; throws std::runtime_error on malformed bytes.
    bool load_state(const std::string& bytes) {
        if (bytes.size() < sizeof elapsed_steps_) {
            throw std::runtime_error("env state of " + std::to_string(bytes.size()) +
                                     " bytes is truncated");
        }
        int elapsed = 0;
        std::memcpy(&elapsed, bytes.data(), sizeof elapsed);
        if (!do_load_state(bytes.substr(sizeof elapsed_steps_))) return false;
        elapsed_steps_ = elapsed;  // only once the env accepted the bytes
        return true;
    }

    // Names of the joints a state reset addresses, in the order reset_to_joint_positions reads
    // them (empty when the env does not support it).
    virtual std::vector<std::string> joint_names() const { return {}; }

    // Starts an episode from the given joint positions (zero joint velocities, root at its initial
    // pose), as used to replay recorded trajectories. Returns false if unsupported; throws
    // std::invalid_argument on a wrong number of positions.
    bool reset_to_joint_positions(const std::vector<double>& qpos, float* obs) {
        elapsed_steps_ = 0;
        return do_reset_to_joint_positions(qpos, obs);
    }

    // Writes the current state's shapes into `scene` (replacing its contents) for rendering;
    // returns false when the env cannot describe itself.
    virtual bool describe_scene(Scene& /*scene*/) const { return false; }

  protected:
    virtual void do_reset(std::optional<uint64_t> seed, float* obs) = 0;
    // Returns reward and terminated; `truncated` is set by step().
    virtual StepOutcome do_step(const double* action, float* obs, double* reward_terms) = 0;
    // Append the env's own state to bytes / restore it from bytes (the base class's counter is
    // already handled). Default: unsupported.
    virtual bool do_save_state(std::string& /*bytes*/) const { return false; }
    virtual bool do_load_state(const std::string& /*bytes*/) { return false; }
    virtual bool do_reset_to_joint_positions(const std::vector<double>& /*qpos*/, float* /*obs*/) {
        return false;
    }

  private:
    int elapsed_steps_ = 0;
};

// Options every env constructor receives. `time_scale` K >= 1 divides the control step by K
// (fine time discretisation); envs without a time scale reject K != 1. `time_feature` is the
// registry's (EnvRegistry::make wraps the env in TimeFeatureEnv), and so is `clip_actions`
// (ClipActionEnv); env constructors ignore both.
struct EnvOptions {
    int time_scale = 1;
    bool time_feature = false;
    bool clip_actions = false;
};

}  // namespace acerac
