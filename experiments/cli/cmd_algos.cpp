// acerac algos: the registered algorithms (what tests, the smoke run and sweeps iterate over).
#include <cstdio>

#include "acerac/core/agent/agent.h"
#include "experiments/cli/commands.h"

namespace acerac::cli {

void add_algos_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("algos", "list the registered algorithms");
    auto names_only = std::make_shared<bool>(false);
    cmd->add_flag("--names", *names_only, "print the names only, one per line");
    cmd->callback([names_only] {
        for (const auto& name : agent_registry().names()) {
            if (*names_only) {
                std::printf("%s\n", name.c_str());
            } else {
                std::printf("%-8s %s\n", name.c_str(),
                            agent_registry().get(name).description.c_str());
            }
        }
    });
}

}  // namespace acerac::cli
