// acerac: the command-line entry point (train, evaluate, rollout, replay, envs, algos).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <stdexcept>

#include "acerac/core/agent.h"
#include "acerac/core/config_file.h"
#include "acerac/core/trainer.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"
#include "experiments/cli/plugins.h"

namespace {

// train's flags depend on the algorithm, so --algo and --env are looked up before parsing, on
// the command line or else in the --config file (or the --resume folder's config.ini).
std::pair<std::string, std::string> algo_and_env(int argc, char** argv) {
    std::string config = acerac::cli::scan_flag(argc, argv, "--config");
    const std::string resume = acerac::cli::scan_flag(argc, argv, "--resume");
    if (config.empty() && !resume.empty()) {
        config = resume + "/config.ini";
        if (!std::filesystem::exists(config)) {
            throw std::invalid_argument("--resume: '" + resume +
                                        "' is not a run folder (no config.ini)");
        }
    }
    acerac::ConfigFile file;
    if (!config.empty()) file = acerac::read_config_file(config);  // unreadable or malformed
    auto value = [&](const std::string& name) {
        const std::string flag = acerac::cli::scan_flag(argc, argv, "--" + name);
        return flag.empty() ? file.value(name) : flag;
    };
    return {value("algo"), value("env")};
}

}  // namespace

int main(int argc, char** argv) {
    // glibc would mmap/munmap every tensor >= 128 KiB; page faults dominate an update in these VMs
    // (3x slower; docs/performance.md#allocator-thresholds). Keep large blocks in the heap instead.
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);

    CLI::App app{"acerac: reinforcement learning with autocorrelated actions (ACERAC)\n"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "help for every subcommand");
    try {
        acerac::cli::load_plugins(acerac::cli::plugin_paths(argc, argv));
        acerac::cli::add_plugin_option(app);
        acerac::cli::add_algos_command(app);
        acerac::cli::add_envs_command(app);
        acerac::cli::add_rollout_command(app);
        acerac::cli::add_replay_command(app);
        acerac::cli::add_evaluate_command(app);
        const auto [algo, env] = algo_and_env(argc, argv);
        acerac::cli::add_train_command(app, algo, env,
                                       acerac::cli::scan_flag(argc, argv, "--config-set"));
        // Deprecated option names on the command line become the current ones.
        std::unique_ptr<acerac::AgentFactory> factory;
        if (acerac::agent_registry().contains(algo))
            factory = acerac::agent_registry().get(algo).make_factory();
        acerac::TrainOptions train_options;
        const auto renames = acerac::cli::renamed_options(train_options, factory.get());
        std::vector<std::string> args =
            acerac::cli::rename_flags(std::vector<std::string>(argv + 1, argv + argc), renames);
        std::reverse(args.begin(), args.end());  // CLI11 takes them last-first
        app.parse(args);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    } catch (const std::invalid_argument& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    } catch (const std::runtime_error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "internal error: %s\n", e.what());
        return 1;
    }
    return acerac::cli::exit_code();
}
