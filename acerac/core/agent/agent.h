// The agent interface every algorithm implements, and the registry that names them.
//
// An algorithm registers itself from its own source file:
//   ACERAC_REGISTER_AGENT("sac", SacAgent, SacOptions, "Soft Actor-Critic (Haarnoja et al. 2018)");
// and its folder's CMakeLists.txt calls acerac_add_agent(NAME sac SOURCES ...), which links it
// into the `acerac` program and tests and tells it where its per-env config files are.
#pragma once

#include <torch/types.h>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "acerac/core/agent/metrics.h"
#include "acerac/core/agent/options.h"
#include "acerac/core/agent/seeding.h"
#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/env/env.h"
#include "acerac/core/env/vec_env.h"

namespace acerac {

enum class ActMode {
    kExplore,        // the behaviour policy used for training (stochastic)
    kDeterministic,  // the policy's mean, for evaluation; must not touch exploration state
};

// What an agent is built for.
struct AgentContext {
    EnvSpec spec;       // actions are normalised to [-1, 1]^act_dim by the VecEnv
    int num_envs = 1;   // training envs acting in parallel (per-env exploration state)
    uint64_t seed = 0;  // drives every random number the agent draws (see make_agent)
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
    virtual void save(TensorArchive& archive) const = 0;
    virtual void load(const TensorArchive& archive) = 0;
};

// Builds an agent with its initial parameters drawn from the parameter stream of context.seed:
// the global generator LibTorch's initialisers use is seeded for the construction only, so the
// weights do not depend on anything drawn before. Every agent the registry makes comes from here.
template <typename AgentT, typename Options>
std::unique_ptr<AgentT> make_agent(const AgentContext& context, const Options& options) {
    ScopedGlobalSeed seeded(derive_seed(context.seed, SeedStream::kParameters));
    return std::make_unique<AgentT>(context, options);
}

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
        return make_agent<AgentT>(context, options_);
    }
    Options& options() { return options_; }

  private:
    Options options_;
};

struct AgentEntry {
    std::string name;
    std::string description;
    std::function<std::unique_ptr<AgentFactory>()> make_factory;
    std::string config_dir;  // per-env defaults <config_dir>/<Env>.ini ("" for none)
};

class AgentRegistry {
  public:
    void add(AgentEntry entry);                            // throws for a duplicate name
    const AgentEntry& get(const std::string& name) const;  // throws UnknownName
    bool contains(const std::string& name) const;
    std::vector<std::string> names() const;  // sorted

  private:
    std::vector<AgentEntry> entries_;
};

AgentRegistry& agent_registry();

// Registers AgentT under `name` while the program (or a plugin) loads.
template <typename AgentT, typename Options>
struct AgentRegistrar {
    AgentRegistrar(const char* name, const char* description, const char* config_dir) {
        agent_registry().add(AgentEntry{
            name, description,
            [] { return std::make_unique<SimpleAgentFactory<AgentT, Options>>(); }, config_dir});
    }
};

}  // namespace acerac

// Set by acerac_add_agent() for an algorithm folder's sources: its configs/ folder.
#ifndef ACERAC_AGENT_CONFIG_DIR
#define ACERAC_AGENT_CONFIG_DIR ""
#endif

#define ACERAC_REGISTER_AGENT(name, AgentT, OptionsT, description)                      \
    static const ::acerac::AgentRegistrar<AgentT, OptionsT> acerac_registrar_##AgentT { \
        name, description, ACERAC_AGENT_CONFIG_DIR                                      \
    }
