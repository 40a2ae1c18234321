// Everything between parsed options and a ready run, in one place (docs/training.md#run-setup):
// registered names, config files and sets, --time-scale rescaling of the loop's and the
// algorithm's options, validation, the env options, the memory check, compute threads, seeding and
// the agent. `acerac train` goes
// through it, and so does a program that trains through the library.
#pragma once

#include <spdlog/logger.h>

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/env/env.h"
#include "acerac/core/run/trainer.h"

namespace acerac {

// A run as asked for: names and options as given (flags, or a library user's code), and the
// config files below them.
struct RunSpec {
    std::string algo;  // a registered name (any case); "": the config file's `algo`
    std::string env;   // likewise
    TrainOptions options;
    std::unique_ptr<AgentFactory> algorithm;  // the algorithm's options; null: its defaults
    // Options the user set by name ("eval_every"): config files do not override them, and
    // --time-scale keeps them as given.
    std::set<std::string> explicit_fields;
    // A config file (`--config`; a run's config.ini repeats that run): its values set every
    // option not explicit; "" for none.
    std::string config_file;
    // The algorithm's per-env defaults (docs/training.md#config-files), under the config file:
    // configs/<Env>.ini, or configs/<config_set>/<Env>.ini for a named set (which must exist).
    bool per_env_defaults = true;
    std::string config_set;
};

// The env options of a run's envs (training, evaluation, filming, `evaluate`).
EnvOptions run_env_options(const TrainOptions& options);

class RunSetup {
  public:
    // Resolves the spec: the config file read, registered names (env first), the per-env
    // defaults read, both files applied (old keys warned about: warnings()); with --time-scale K >
    // 1 and rescale_for_time_scale, every option of the loop and of the algorithm not in
    // explicit_fields rescaled by its time meaning, once (the resolved options say
    // rescale_for_time_scale = false, so their config.ini reads back unchanged); then both
    // validated. Throws std::invalid_argument naming the bad value (and the file, for a value
    // that came from one), std::runtime_error for an unreadable file.
    explicit RunSetup(RunSpec spec);

    const std::string& algo() const { return spec_.algo; }
    const std::string& env() const { return spec_.env; }
    const TrainOptions& options() const { return spec_.options; }
    AgentFactory& algorithm() { return *spec_.algorithm; }
    EnvOptions env_options() const { return run_env_options(spec_.options); }
    // The per-env defaults file that was read ("" for none).
    const std::string& defaults_path() const { return defaults_path_; }
    // One line per deprecated key read from a file ("FILE:LINE: key 'x' is deprecated, ...").
    const std::vector<std::string>& warnings() const { return warnings_; }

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
    void apply_config_files();
    RunSpec spec_;
    std::string defaults_path_;
    std::map<std::string, std::string> sources_;  // field name → the file that set it
    std::vector<std::string> warnings_;
};

}  // namespace acerac
