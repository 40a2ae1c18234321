// The acerac command line as a function: main() calls it, and the tests run whole command lines
// in-process through it (tests/robust/test_int_options.cpp).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <stdexcept>

#include "acerac/core/agent.h"
#include "acerac/core/config_file.h"
#include "acerac/core/run_failure.h"
#include "acerac/core/trainer.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"
#include "experiments/cli/plugins.h"

namespace acerac::cli {

namespace {

// train's flags depend on the algorithm, so --algo and --env are looked up before parsing, on
// the command line or else in the --config file (or the --resume folder's config.ini).
std::pair<std::string, std::string> algo_and_env(int argc, char** argv) {
    std::string config = scan_flag(argc, argv, "--config");
    const std::string resume = scan_flag(argc, argv, "--resume");
    if (config.empty() && !resume.empty()) {
        config = resume + "/config.ini";
        if (!std::filesystem::exists(config)) {
            throw std::invalid_argument("--resume: '" + resume +
                                        "' is not a run folder (no config.ini)");
        }
    }
    ConfigFile file;
    if (!config.empty()) file = read_config_file(config);  // unreadable or malformed
    auto value = [&](const std::string& name) {
        const std::string flag = scan_flag(argc, argv, "--" + name);
        return flag.empty() ? file.value(name) : flag;
    };
    return {value("algo"), value("env")};
}

}  // namespace

int run_command_line(int argc, char** argv) {
    exit_code() = 0;
    CLI::App app{"acerac: reinforcement learning with autocorrelated actions (ACERAC)\n"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "help for every subcommand");
    try {
        load_plugins(plugin_paths(argc, argv));
        add_plugin_option(app);
        add_algos_command(app);
        add_envs_command(app);
        add_rollout_command(app);
        add_replay_command(app);
        add_evaluate_command(app);
        const auto [algo, env] = algo_and_env(argc, argv);
        add_train_command(app, algo, env, scan_flag(argc, argv, "--config-set"));
        require_plain_integers(app);
        // Deprecated option names on the command line become the current ones.
        std::unique_ptr<AgentFactory> factory;
        if (agent_registry().contains(algo)) factory = agent_registry().get(algo).make_factory();
        TrainOptions train_options;
        const auto renames = renamed_options(train_options, factory.get());
        std::vector<std::string> args =
            rename_flags(std::vector<std::string>(argv + 1, argv + argc), renames);
        std::reverse(args.begin(), args.end());  // CLI11 takes them last-first
        app.parse(args);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    } catch (const RunFailure& e) {  // a failed write, a non-finite number
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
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
    return exit_code();
}

}  // namespace acerac::cli
