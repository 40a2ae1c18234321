// The plumbing every off-policy agent shares (SB3's split: the algorithm writes only its gradient
// step). The base stores every transition in a replay ring, gates learning, runs the gradient
// steps, averages their metrics and checkpoints the replay, the random streams and the counters.
//
// One meaning for every off-policy agent (docs/glossary.md):
//   - learning starts once `learning_starts` transitions are stored (all envs together);
//   - `gradient_steps` are per environment step, i.e. per transition: one vector step of N envs
//     gives N × gradient_steps gradient steps, run after each vector step or, with
//     `train_every` k, k × N × gradient_steps of them after every k-th vector step;
//   - the replay holds `buffer_size` transitions in all: each env column ceil(buffer_size / N).
#pragma once

#include <torch/types.h>

#include <vector>

#include "acerac/core/agent/learning_agent.h"
#include "acerac/core/agent/normalization.h"
#include "acerac/core/agent/replay.h"

namespace acerac {

struct OffPolicyOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(int64_t, buffer_size, 1'000'000,
                  "replay capacity in transitions, all envs together (papers: 1e6)", kStepCount,
                  Rule::at_least(1), "memory", "memory_size");
    ACERAC_OPTION(int64_t, batch_size, 256, "minibatch size (rows per gradient step)", kNone,
                  Rule::at_least(1));
    ACERAC_OPTION(int64_t, learning_starts, 1000,
                  "transitions stored (all envs together) before the first gradient step",
                  kStepCount, Rule::at_least(0));
    ACERAC_OPTION(int64_t, gradient_steps, 1,
                  "gradient steps per environment step (N envs: N x this per vector step)", kNone,
                  Rule::at_least(1));
    ACERAC_OPTION(int64_t, train_every, 1,
                  "vector steps between update phases, each of train-every x gradient-steps "
                  "gradient steps per env: the ratio to env steps stays --gradient-steps (SB3's "
                  "train_freq; the zoo's PyBullet SAC: 8)",
                  kNone, Rule::at_least(1));
    // The replay keeps raw observations and rewards; minibatches are normalised when they are
    // read, with the current statistics (as SB3), so stored rows stay valid as those move.
    ACERAC_OPTION_GROUP(NormalizationOptions, normalization, NormalizationOptions());
    ACERAC_OPTIONS_END;
};

class OffPolicyAgent : public LearningAgent {
  public:
    // Stores the transitions, plus the acting-time values remember()ed by select_action().
    void observe(const StepBatch& batch) final;
    // Every train_every-th vector step once learning has started.
    bool ready_to_update() const final;
    // train_every × gradient_steps × num_envs calls of gradient_step(); returns the mean of
    // their metrics.
    Metrics update() final;

    const ReplayStorage& replay() const { return replay_; }
    int64_t gradient_steps_done() const { return gradient_steps_done_; }

  protected:
    // discount: the algorithm's γ (for --normalize-reward). extra_fields: per-transition values
    // the algorithm records at acting time (e.g. the behaviour policy's mean or log-density),
    // filled through remember().
    OffPolicyAgent(const AgentContext& context, const OffPolicyOptions& options, double discount,
                   std::vector<ReplayField> extra_fields = {});

    // One minibatch update, drawn with sampling_rng(); returns its metrics (same names each time).
    // The algorithm also writes learner_state() (LearningAgent); the base checkpoints the rest.
    virtual Metrics gradient_step() = 0;

    // True until learning starts: agents may act uniformly at random then (warm-up).
    bool warming_up() const { return env_steps() < options_.learning_starts(); }
    // n actions uniform on [-1, 1]^act_dim from the exploration stream: the warm-up actions
    // (SB3 samples the action space until learning starts).
    torch::Tensor uniform_actions(int64_t n);
    const OffPolicyOptions& off_policy_options() const { return options_; }

  private:
    void buffer_state(StateArchive& state) final;

    OffPolicyOptions options_;
    ReplayStorage replay_;
    int64_t gradient_steps_done_ = 0;
};

}  // namespace acerac
