#include "acerac/core/agent/learning_agent.h"

#include <torch/torch.h>

#include <algorithm>
#include <stdexcept>

#include "acerac/core/archive/state_archive.h"

namespace acerac {

std::vector<ReplayField> transition_fields(int obs_dim, int act_dim) {
    return {{"obs", {obs_dim}, torch::kFloat32},
            {"action", {act_dim}, torch::kFloat32},  // as the agent sent it, unclipped
            {"reward", {}, torch::kFloat32},
            {"next_obs", {obs_dim}, torch::kFloat32},  // the true final obs at episode ends
            {"terminated", {}, torch::kBool},
            {"truncated", {}, torch::kBool},
            {"episode_start", {}, torch::kBool}};
}

LearningAgent::LearningAgent(const AgentContext& context, const NormalizationOptions& normalization,
                             double discount, std::vector<ReplayField> extra_fields)
    : num_envs_(context.num_envs),
      obs_dim_(context.spec.obs_dim),
      act_dim_(context.spec.act_dim),
      fields_(transition_fields(context.spec.obs_dim, context.spec.act_dim)),
      exploration_rng_(make_generator(context.seed, SeedStream::kExploration)),
      sampling_rng_(make_generator(context.seed, SeedStream::kSampling)),
      normalizer_(normalization, context.spec.obs_dim, context.num_envs, discount) {
    for (auto& f : extra_fields) {
        extra_names_.push_back(f.name);
        fields_.push_back(std::move(f));
    }
}

torch::Tensor LearningAgent::act(const torch::Tensor& obs, const torch::Tensor& episode_start,
                                 ActMode mode) {
    if (mode == ActMode::kExplore) normalizer_.observe_obs(obs);
    return select_action(normalizer_.obs(obs), episode_start, mode);
}

void LearningAgent::remember(const std::string& field, const torch::Tensor& value) {
    pending_[field] = value;
}

std::vector<std::pair<std::string, torch::Tensor>> LearningAgent::take_row(const StepBatch& batch) {
    std::vector<std::pair<std::string, torch::Tensor>> row = {
        {"obs", batch.obs},
        {"action", batch.action},
        {"reward", batch.reward},
        {"next_obs", batch.next_obs},
        {"terminated", batch.terminated},
        {"truncated", batch.truncated},
        {"episode_start", batch.episode_start}};
    for (const auto& name : extra_names_) {
        auto it = pending_.find(name);
        if (it == pending_.end()) {
            throw std::logic_error("observe() without an act(kExplore) that remembered '" + name +
                                   "'");
        }
        row.emplace_back(name, it->second);
    }
    pending_.clear();
    env_steps_ += num_envs_;
    return row;
}

void set_learning_rate(torch::optim::Optimizer& optimizer, double lr) {
    for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

double LearningAgent::linear_decay(double value, int64_t decay_steps) const {
    if (decay_steps <= 0) return value;
    const double remaining = 1.0 - static_cast<double>(env_steps_) / decay_steps;
    return value * std::max(remaining, 0.0);
}

void LearningAgent::state(StateArchive& state) {
    state.generator("rng/exploration", exploration_rng_);
    state.generator("rng/sampling", sampling_rng_);
    state.counter("counters/env_steps", env_steps_);
    normalizer_.state(state);
    for (const auto& name : extra_names_) {
        torch::Tensor value = pending_.count(name) ? pending_[name] : torch::Tensor();
        state.optional_tensor("pending/" + name, value);
        if (value.defined()) {
            pending_[name] = value;
        } else {
            pending_.erase(name);
        }
    }
    buffer_state(state);
    state.nested("learner", [&](StateArchive& learner) { learner_state(learner); });
}

void LearningAgent::save(TensorArchive& archive) const {
    StateArchive saving = StateArchive::writer(archive);
    // The one state list serves both directions; when saving it only reads.
    const_cast<LearningAgent*>(this)->state(saving);
}

std::vector<torch::Tensor> LearningAgent::state_values() {
    std::vector<torch::Tensor> values;
    StateArchive collecting(values);
    state(collecting);
    return values;
}

void LearningAgent::load(const TensorArchive& archive) {
    StateArchive loading = StateArchive::reader(archive);
    state(loading);
}

}  // namespace acerac
