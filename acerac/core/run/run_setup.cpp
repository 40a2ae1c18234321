#include "acerac/core/run/run_setup.h"

#include <torch/torch.h>

#include <algorithm>

#include "acerac/core/base/memory_budget.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/compute_threads.h"
#include "acerac/core/run/config_writer.h"
#include "acerac/core/run/time_scale.h"

namespace acerac {

EnvOptions run_env_options(const TrainOptions& options) {
    EnvOptions env_options;
    env_options.time_scale = checked_time_scale(options.time_scale());
    return env_options;
}

RunSetup::RunSetup(RunSpec spec) : spec_(std::move(spec)) {
    spec_.env = env_registry().get(spec_.env).name;      // throws for unknown names
    spec_.algo = agent_registry().get(spec_.algo).name;  // throws: unknown algorithm
    if (!spec_.algorithm) spec_.algorithm = agent_registry().get(spec_.algo).make_factory();
    TrainOptions& options = spec_.options;
    checked_time_scale(options.time_scale());  // before anything is multiplied by it
    if (options.time_scale() > 1 && options.rescale_for_time_scale()) {
        TimeScaleRescaler rescale(options.time_scale(), spec_.explicit_fields);
        visit_options(options, rescale);
        spec_.algorithm->visit(rescale);
        options.rescale_for_time_scale(false);
    }
    options.validate();
    spec_.algorithm->validate();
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
    auto probe = env_registry().get(spec_.env).make(env_options());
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
