#include "experiments/cli/run_loading.h"

#include <filesystem>
#include <stdexcept>

#include "acerac/core/base/config_file.h"
#include "acerac/core/run/checkpoint.h"
#include "acerac/core/run/run_setup.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"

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
    // The run's options, read through the same parser as `train --config`.
    LoadedRun run;
    CLI::App holder;
    const ConfigFile file = read_config_file(config);
    run.algo = file.value("algo");
    run.env = env_registry().get(file.value("env")).name;
    run.factory = agent_registry().get(run.algo).make_factory();
    bind_options(&holder, run.options, *run.factory);
    apply_config(&holder, file, renamed_options(run.options, run.factory.get()), {"algo", "env"});
    run.env_options = run_env_options(run.options);
    const EnvSpec spec = env_registry().make(run.env, run.env_options)->spec();
    AgentContext context{spec, static_cast<int>(run.options.num_envs()),
                         static_cast<uint64_t>(run.options.seed()), 1};
    run.agent = run.factory->make(context);
    CheckpointParts parts;
    parts.agent = run.agent.get();
    parts.global_rng = false;
    Checkpoint(checkpoint, run.algo, run.env).load(parts);
    run.step = parts.counters.step;
    return run;
}

}  // namespace acerac::cli
