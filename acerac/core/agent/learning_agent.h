// What off-policy and on-policy agents share (acerac/core/agent/off_policy.h, on_policy.h): the env
// dimensions, the exploration and sampling random streams derived from the agent's seed, the
// count of observed transitions, the observation and reward normalisation (off by default), and
// the transition rows stored from each StepBatch together with the values the algorithm
// remember()ed at acting time.
#pragma once

#include <torch/optim/optimizer.h>
#include <torch/types.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/agent/normalization.h"
#include "acerac/core/agent/replay.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/archive/tensor_archive.h"

namespace acerac {

// Sets the step-size of every parameter group of optimizer (a scheduled step-size).
void set_learning_rate(torch::optim::Optimizer& optimizer, double lr);

class LearningAgent : public Agent {
  public:
    int64_t env_steps() const { return env_steps_; }  // transitions observed, all envs
    // SB3's lin_<x> schedules (docs/training.md#schedules): value * (1 - env_steps / decay_steps),
    // floored at 0, with the transitions observed so far; decay_steps 0 keeps value.
    double linear_decay(double value, int64_t decay_steps) const;

    // Normalises the observations (docs/normalization.md; training ones join the statistics
    // first), then asks the algorithm's select_action().
    torch::Tensor act(const torch::Tensor& obs, const torch::Tensor& episode_start,
                      ActMode mode) final;
    const Normalizer& normalizer() const { return normalizer_; }

    // Streams, counters and remembered values, then the buffer (buffer_state) and the
    // algorithm's own state (learner_state, under "learner/").
    void save(TensorArchive& archive) const final;
    void load(const TensorArchive& archive) final;
    // Every value of that state (StateArchive's collecting mode), e.g. to compare two agents.
    std::vector<torch::Tensor> state_values();

  protected:
    // discount: the agent's γ (the reward normalisation's return uses it).
    LearningAgent(const AgentContext& context, const NormalizationOptions& normalization,
                  double discount, std::vector<ReplayField> extra_fields);

    // The algorithm's acting: act() without the normalisation, which obs has been through already.
    virtual torch::Tensor select_action(const torch::Tensor& obs,
                                        const torch::Tensor& episode_start, ActMode mode) = 0;

    // Called by select_action(kExplore): value [N, ...] of an extra field for the transitions that
    // follow.
    void remember(const std::string& field, const torch::Tensor& value);

    // Every stored field: the transition's (transition_fields) and then the extras.
    const std::vector<ReplayField>& stored_fields() const { return fields_; }
    // The row to store for batch: its transition plus the remembered extras (which it consumes);
    // counts the transitions. Throws std::logic_error when an extra was not remembered.
    std::vector<std::pair<std::string, torch::Tensor>> take_row(const StepBatch& batch);

    // The replay or rollout and its counters (the off- and on-policy bases).
    virtual void buffer_state(StateArchive& state) = 0;
    // Networks, optimisers and any state of the algorithm's own, listed once for save and load.
    virtual void learner_state(StateArchive& state) = 0;

    torch::Generator& exploration_rng() { return exploration_rng_; }
    torch::Generator& sampling_rng() { return sampling_rng_; }
    int num_envs() const { return num_envs_; }
    int obs_dim() const { return obs_dim_; }
    int act_dim() const { return act_dim_; }
    Normalizer& mutable_normalizer() { return normalizer_; }

  private:
    void state(StateArchive& state);

    int num_envs_, obs_dim_, act_dim_;
    std::vector<ReplayField> fields_;
    std::vector<std::string> extra_names_;
    std::map<std::string, torch::Tensor> pending_;
    torch::Generator exploration_rng_, sampling_rng_;
    Normalizer normalizer_;
    int64_t env_steps_ = 0;
};

// The fields every stored transition has, in this order.
std::vector<ReplayField> transition_fields(int obs_dim, int act_dim);

}  // namespace acerac
