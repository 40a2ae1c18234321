// The agent interface every algorithm implements, and the registry that names them.
#pragma once

#include <torch/serialize/archive.h>
#include <torch/types.h>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "acerac/core/env.h"
#include "acerac/core/options.h"
#include "acerac/core/vec_env.h"

namespace acerac {

enum class ActMode {
    kExplore,        // the behaviour policy used for training (stochastic)
    kDeterministic,  // the policy's mean, for evaluation; must not touch exploration state
};

// Named training metrics, in a fixed order, as returned by Agent::update().
struct Metrics {
    std::vector<std::pair<std::string, double>> values;
    void add(const std::string& name, double value) { values.emplace_back(name, value); }
    bool empty() const { return values.empty(); }
    // Element-wise sum with another gradient step's metrics (the same names in the same order),
    // and the division that turns such a sum into the mean over the steps of one update().
    void accumulate(const Metrics& step) {
        if (values.empty()) {
            values = step.values;
            return;
        }
        for (size_t i = 0; i < values.size(); ++i) values[i].second += step.values[i].second;
    }
    void divide(double count) {
        for (auto& v : values) v.second /= count;
    }
};

// What an agent is built for.
struct AgentContext {
    EnvSpec spec;       // actions are normalised to [-1, 1]^act_dim by the VecEnv
    int num_envs = 1;   // training envs acting in parallel (per-env exploration state)
    uint64_t seed = 0;  // drives every random number the agent draws
    // Threads an agent may use inside update() for independent work (actor vs critic); results
    // must not depend on it. The caller keeps BLAS at one thread per stream when this is > 1.
    int update_threads = 1;
};

class Agent {
  public:
    virtual ~Agent() = default;

    // Actions [N, act_dim] (float32, normalised units, unclipped) for observations [N, obs_dim].
    // episode_start [N] (bool) marks observations that begin an episode (per-env noise resets).
    // N is the training env count for kExplore and anything for kDeterministic.
    virtual torch::Tensor act(const torch::Tensor& obs, const torch::Tensor& episode_start,
                              ActMode mode) = 0;

    // The transitions that followed the last kExplore act() call.
    virtual void observe(const StepBatch& batch) = 0;

    // Whether update() should be called now (off-policy: after learning starts; on-policy: at
    // the end of a horizon). Called once after every observe().
    virtual bool ready_to_update() const = 0;

    // One round of learning (e.g. c gradient steps); returns named metrics.
    virtual Metrics update() = 0;

    // Everything needed to continue training exactly: networks, optimisers, replay, noise, RNG.
    virtual void save(torch::serialize::OutputArchive& archive) const = 0;
    virtual void load(torch::serialize::InputArchive& archive) = 0;
};

// Builds agents of one algorithm; holds that algorithm's options until make() is called.
class AgentFactory {
  public:
    virtual ~AgentFactory() = default;
    // Exposes the options fields (CLI flags, config files).
    virtual void visit(OptionVisitor& visitor) = 0;
    // Checks the options; throws std::invalid_argument naming the bad field and value.
    virtual void validate() const {}
    virtual std::unique_ptr<Agent> make(const AgentContext& context) const = 0;
};

// A factory that stores an Options struct and forwards to a constructor Agent(ctx, options).
template <typename AgentT, typename Options>
class SimpleAgentFactory : public AgentFactory {
  public:
    void visit(OptionVisitor& visitor) override { visit_options(options_, visitor); }
    void validate() const override { options_.validate(); }
    std::unique_ptr<Agent> make(const AgentContext& context) const override {
        return std::make_unique<AgentT>(context, options_);
    }
    Options& options() { return options_; }

  private:
    Options options_;
};

struct AgentEntry {
    std::string name;
    std::string description;
    std::function<std::unique_ptr<AgentFactory>()> make_factory;
};

class AgentRegistry {
  public:
    void add(AgentEntry entry);
    const AgentEntry& get(const std::string& name) const;  // throws UnknownName
    bool contains(const std::string& name) const;
    std::vector<std::string> names() const;

  private:
    std::vector<AgentEntry> entries_;
};

AgentRegistry& agent_registry();

// Registration helper: registry.add(agent_entry<MyAgent, MyOptions>("name", "description")).
template <typename AgentT, typename Options>
AgentEntry agent_entry(std::string name, std::string description) {
    return AgentEntry{std::move(name), std::move(description),
                      [] { return std::make_unique<SimpleAgentFactory<AgentT, Options>>(); }};
}

}  // namespace acerac
