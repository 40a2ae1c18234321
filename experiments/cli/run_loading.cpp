#include "experiments/cli/run_loading.h"

#include <filesystem>
#include <stdexcept>

#include "acerac/core/run/checkpoint.h"
#include "acerac/core/run/run_setup.h"

namespace fs = std::filesystem;

namespace acerac::cli {

LoadedRun load_run(const std::string& run_dir) {
    const std::string config = run_dir + "/config.ini";
    const std::string checkpoint = Checkpoint::path_in(run_dir);
    if (!fs::exists(config)) {
        throw std::invalid_argument("'" + run_dir + "' is not a run folder (no config.ini)");
    }
    if (!fs::exists(checkpoint)) {
        throw std::invalid_argument("'" + run_dir + "' has no " + kCheckpointFile +
                                    " (the run wrote none: --checkpoint-every 0, or it was "
                                    "stopped before its first checkpoint)");
    }
    // The run's options through the core's run setup, as `train --config config.ini` reads them
    // (without per-env defaults: config.ini holds every option).
    LoadedRun run;
    RunSpec spec;
    spec.config_file = config;
    spec.per_env_defaults = false;
    RunSetup setup(std::move(spec));
    run.algo = setup.algo();
    run.env = setup.env();
    run.options = setup.options();
    run.env_options = setup.env_options();
    const EnvSpec env_spec = env_registry().make(run.env, run.env_options)->spec();
    AgentContext context{env_spec, static_cast<int>(run.options.num_envs()),
                         static_cast<uint64_t>(run.options.seed()), 1};
    run.agent = setup.algorithm().make(context);
    CheckpointParts parts;
    parts.agent = run.agent.get();
    parts.global_rng = false;
    Checkpoint(checkpoint, run.algo, run.env).load(parts);
    run.step = parts.counters.step;
    return run;
}

}  // namespace acerac::cli
