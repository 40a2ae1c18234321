#include <cstdio>

#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "experiments/cli/commands.h"

namespace acerac::cli {

void add_envs_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("envs", "list the environments with their dimensions");
    cmd->callback([] {
        std::printf("%-12s %7s %7s %10s %9s  %s\n", "name", "obs_dim", "act_dim", "max_steps", "dt",
                    "description (aliases)");
        for (const auto& name : env_registry().names()) {
            const EnvEntry& entry = env_registry().get(name);
            auto env = entry.make(EnvOptions{});
            const EnvSpec& s = env->spec();
            std::printf("%-12s %7d %7d %10d %9.6g  %s (%s)\n", s.name.c_str(), s.obs_dim, s.act_dim,
                        s.max_episode_steps, s.control_dt, entry.description.c_str(),
                        join(entry.aliases, ", ").c_str());
        }
    });
}

}  // namespace acerac::cli
