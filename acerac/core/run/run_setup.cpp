#include "acerac/core/run/run_setup.h"

#include <torch/torch.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "acerac/core/base/memory_budget.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/compute_threads.h"
#include "acerac/core/run/config_writer.h"
#include "acerac/core/run/run_config.h"
#include "acerac/core/run/time_scale.h"

namespace acerac {

EnvOptions run_env_options(const TrainOptions& options) {
    EnvOptions env_options;
    env_options.time_scale = checked_time_scale(options.time_scale());
    env_options.time_feature = options.time_feature();
    env_options.clip_actions = options.clip_actions();
    return env_options;
}

namespace {

// "--gamma must be ... (key 'gamma' in FILE)" for a value a config file gave.
[[noreturn]] void rethrow_naming_file(const std::invalid_argument& e,
                                      const std::map<std::string, std::string>& sources) {
    const std::string message = e.what();
    for (const auto& [name, file] : sources) {
        const std::string key = kebab(name);
        if (message.find("--" + key + " ") != std::string::npos)
            throw std::invalid_argument(message + " (key '" + key + "' in " + file + ")");
    }
    throw e;
}

}  // namespace

RunSetup::RunSetup(RunSpec spec) : spec_(std::move(spec)) {
    apply_config_files();
    TrainOptions& options = spec_.options;
    checked_time_scale(options.time_scale());  // before anything is multiplied by it
    if (options.time_scale() > 1 && options.rescale_for_time_scale()) {
        TimeScaleRescaler rescale(options.time_scale(), spec_.explicit_fields);
        visit_options(options, rescale);
        spec_.algorithm->visit(rescale);
        options.rescale_for_time_scale(false);
    }
    try {
        options.validate();
        spec_.algorithm->validate();
    } catch (const std::invalid_argument& e) {
        rethrow_naming_file(e, sources_);
    }
}

// The config file gives the names the spec leaves empty; the names give the per-env defaults;
// then both files set the options not given explicitly, the config file first.
void RunSetup::apply_config_files() {
    std::vector<ConfigFile> files;
    if (!spec_.config_file.empty()) files.push_back(read_config_file(spec_.config_file));
    auto named = [&](std::string& name, const char* key) {
        if (name.empty() && !files.empty()) name = files.front().value(key);
        if (!name.empty()) return;
        std::string message = std::string("--") + key + " is required";
        if (!files.empty()) {
            std::error_code error;
            const bool empty = std::filesystem::file_size(spec_.config_file, error) == 0 && !error;
            message += ": neither the command line nor " + spec_.config_file + " gives it" +
                       (empty ? " (the file is empty)" : "");
        }
        throw std::invalid_argument(message);
    };
    named(spec_.algo, "algo");
    named(spec_.env, "env");
    spec_.env = env_registry().get(spec_.env).name;      // throws for unknown names
    spec_.algo = agent_registry().get(spec_.algo).name;  // throws: unknown algorithm
    if (!spec_.algorithm) spec_.algorithm = agent_registry().get(spec_.algo).make_factory();
    checked_time_scale(spec_.options.time_scale());  // its own words, before any file's values
    if (spec_.per_env_defaults) {
        defaults_path_ = per_env_defaults_path(spec_.algo, spec_.env, spec_.config_set);
        if (!defaults_path_.empty()) files.push_back(read_config_file(defaults_path_));
    }
    const AppliedConfig applied =
        acerac::apply_config_files(files, spec_.options, *spec_.algorithm, spec_.explicit_fields);
    sources_ = applied.sources;
    warnings_ = applied.warnings;
}

std::string RunSetup::config_ini(const std::string& header) {
    std::string config = header;
    ConfigWriter writer(config);
    std::string algo = spec_.algo, env = spec_.env;
    writer.field(FieldInfo{"algo", "algorithm", TimeMeaning::kNone, Rule::any(), {}}, algo);
    writer.field(FieldInfo{"env", "environment", TimeMeaning::kNone, Rule::any(), {}}, env);
    writer.section("training loop");
    visit_options(spec_.options, writer);
    writer.section("algorithm " + spec_.algo);
    spec_.algorithm->visit(writer);
    return config;
}

std::unique_ptr<Agent> RunSetup::make_agent() {
    const TrainOptions& o = spec_.options;
    // The probe env checks the env options before any file exists, and measures what each of
    // the run's envs will take.
    const double heap_before = heap_in_use_bytes();
    auto probe = env_registry().make(spec_.env, env_options());
    const double env_bytes = std::max(0.0, heap_in_use_bytes() - heap_before);
    const int64_t envs = o.num_envs() + o.eval_episodes();
    require_memory(static_cast<double>(envs) * env_bytes,
                   "--num-envs " + std::to_string(o.num_envs()) + " (with " +
                       std::to_string(o.eval_episodes()) + " evaluation envs)",
                   std::to_string(envs) + " envs x " + format_bytes(env_bytes) + " measured");
    AgentContext context{probe->spec(), static_cast<int>(o.num_envs()),
                         static_cast<uint64_t>(o.seed()), static_cast<int>(o.update_threads())};
    configure_compute_threads(context.update_threads);
    // The agent's own streams derive from the seed; the global generator is seeded too, so that
    // any draw without a stream of its own repeats (the checkpoint keeps it: loop/torch_rng).
    torch::manual_seed(static_cast<uint64_t>(o.seed()));
    return spec_.algorithm->make(context);
}

TrainerSetup RunSetup::trainer_setup(std::unique_ptr<Agent> agent, std::string run_dir,
                                     std::shared_ptr<spdlog::logger> logger, bool resume) const {
    TrainerSetup setup;
    setup.options = spec_.options;
    setup.algo = spec_.algo;
    setup.env_name = spec_.env;
    setup.agent = std::move(agent);
    setup.run_dir = std::move(run_dir);
    setup.logger = std::move(logger);
    setup.resume = resume;
    return setup;
}

}  // namespace acerac
