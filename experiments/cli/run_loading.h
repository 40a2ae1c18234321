// A finished or interrupted run's agent, rebuilt from its config.ini and last checkpoint: what
// `acerac evaluate` and `acerac rollout --policy RUN_DIR` act with.
#pragma once

#include <memory>
#include <string>

#include "acerac/core/agent/agent.h"
#include "acerac/core/env/env.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/trainer.h"

namespace acerac::cli {

struct LoadedRun {
    std::string algo, env;
    TrainOptions options;          // the run's, as its config.ini has them
    EnvOptions env_options;        // the env as the run made it (time scale included)
    std::unique_ptr<Agent> agent;  // the checkpoint's state
    int64_t step = 0;              // the checkpoint's env step
};

// Throws std::invalid_argument naming run_dir when it is not a run folder or has no checkpoint.
// Loads the agent alone: the loop's state and the global generator stay as they are.
LoadedRun load_run(const std::string& run_dir);

}  // namespace acerac::cli
