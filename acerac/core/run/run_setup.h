// Everything between parsed options and a ready run, in one place (docs/training.md#run-setup):
// registered names, --time-scale rescaling of the loop's and the algorithm's options, validation,
// the env options, the memory check, compute threads, seeding and the agent. `acerac train` goes
// through it, and so does a program that trains through the library.
#pragma once

#include <spdlog/logger.h>

#include <memory>
#include <set>
#include <string>

#include "acerac/core/agent/agent.h"
#include "acerac/core/env/env.h"
#include "acerac/core/run/trainer.h"

namespace acerac {

// A run as asked for: names and options as parsed from flags and config files.
struct RunSpec {
    std::string algo;  // a registered name (any case)
    std::string env;
    TrainOptions options;
    std::unique_ptr<AgentFactory> algorithm;  // the algorithm's options; null: its defaults
    // Options the user set by name ("eval_every"): --time-scale keeps them as given.
    std::set<std::string> explicit_fields;
};

// The env options of a run's envs (training, evaluation, filming, `evaluate`).
EnvOptions run_env_options(const TrainOptions& options);

class RunSetup {
  public:
    // Resolves the spec: registered names (env first); with --time-scale K > 1 and
    // rescale_for_time_scale, every option of the loop and of the algorithm not in
    // explicit_fields rescaled by its time meaning, once (the resolved options say
    // rescale_for_time_scale = false, so their config.ini reads back unchanged); then both
    // validated. Throws std::invalid_argument naming the bad value.
    explicit RunSetup(RunSpec spec);

    const std::string& algo() const { return spec_.algo; }
    const std::string& env() const { return spec_.env; }
    const TrainOptions& options() const { return spec_.options; }
    AgentFactory& algorithm() { return *spec_.algorithm; }
    EnvOptions env_options() const { return run_env_options(spec_.options); }

    // The resolved configuration as config.ini text, after `header` (comment lines).
    std::string config_ini(const std::string& header);

    // The run's agent: a probe env gives the spec and measures what one env takes (the run's
    // training and evaluation envs together must fit in memory, else std::invalid_argument);
    // compute threads are set for update_threads; LibTorch's global generator is seeded with the
    // run's seed (docs/glossary.md#seeding).
    std::unique_ptr<Agent> make_agent();

    // The trainer's setup for an existing run_dir with the agent from make_agent().
    TrainerSetup trainer_setup(std::unique_ptr<Agent> agent, std::string run_dir,
                               std::shared_ptr<spdlog::logger> logger, bool resume) const;

  private:
    RunSpec spec_;
};

}  // namespace acerac
