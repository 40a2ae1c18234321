// The acerac command line as a function: main() calls it, and the tests run whole command lines
// in-process through it (tests/robust/test_int_options.cpp).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "acerac/core/agent/agent.h"
#include "acerac/core/base/config_file.h"
#include "acerac/core/base/run_failure.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"  // UnknownName
#include "acerac/core/run/trainer.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"
#include "experiments/cli/plugins.h"

namespace acerac::cli {

namespace {

// train's flags depend on the algorithm, so --algo is looked up before parsing, on the command
// line or else in the --config file (or the --resume folder's config.ini).
std::string algo_named(int argc, char** argv) {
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
    // The name as registered ("SAC" is sac), so that the algorithm's options are found; an
    // unknown name is reported later, with its choices.
    std::string algo = value("algo");
    try {
        if (!algo.empty()) algo = agent_registry().get(algo).name;
    } catch (const UnknownName&) {
    }
    return algo;
}

// The long names ("window-length") of a subcommand's options.
std::set<std::string> long_names(const CLI::App& command) {
    std::set<std::string> names{"help", "help-all"};
    for (const CLI::Option* opt : command.get_options())
        for (const std::string& name : opt->get_lnames()) names.insert(name);
    return names;
}

// A better message than CLI11's "The following arguments were not expected: 8 --window-length"
// for the first flag the subcommand does not know: whose option it is, or the flag it is close
// to; "" when there is nothing to add.
std::string explain_unknown_flag(const CLI::App& app, int argc, char** argv,
                                 const std::string& algo) {
    const CLI::App* command = nullptr;
    std::string command_name;
    for (int i = 1; i < argc && !command; ++i) {
        for (const CLI::App* sub : app.get_subcommands({}))
            if (sub->get_name() == argv[i]) command = sub, command_name = argv[i];
    }
    if (!command) return "";
    const std::set<std::string> known = long_names(*command);
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg.rfind("--", 0) != 0 || arg.size() == 2) continue;
        const std::string name = arg.substr(2, arg.find('=') - 2);  // npos - 2: to the end
        if (known.count(name)) continue;
        if (command_name == "train") {
            std::vector<std::string> owners;
            for (const std::string& other : agent_registry().names()) {
                if (other == algo) continue;
                CLI::App probe;
                add_train_command(probe, other);
                if (long_names(*probe.get_subcommand("train")).count(name)) owners.push_back(other);
            }
            if (!owners.empty()) {
                const std::string whose = "--" + name + " is an option of " + join(owners, ", ");
                if (algo.empty()) return whose + " (name the algorithm with --algo)";
                return whose + ", not of " + algo + " (acerac train --algo " + algo +
                       " --help lists " + algo + "'s)";
            }
        }
        std::vector<std::string> flags(known.begin(), known.end());
        const std::string close = closest_choice(name, flags);
        return "unknown option --" + name +
               (close.empty() ? "" : " (did you mean --" + close + "?)") + "; acerac " +
               command_name + (command_name == "train" && !algo.empty() ? " --algo " + algo : "") +
               " --help lists the options";
    }
    return "";
}

}  // namespace

int run_command_line(int argc, char** argv) {
    exit_code() = 0;
    if (argc >= 2 && is_tool_command(argv[1]))
        return run_tool_command(argv[1], std::vector<std::string>(argv + 2, argv + argc));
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
        add_tool_commands(app);
        const std::string algo = algo_named(argc, argv);
        add_train_command(app, algo);
        require_value_rules(app);
        // Deprecated option names on the command line become the current ones.
        std::unique_ptr<AgentFactory> factory;
        if (agent_registry().contains(algo)) factory = agent_registry().get(algo).make_factory();
        TrainOptions train_options;
        const auto renames = renamed_options(train_options, factory.get());
        std::vector<std::string> args =
            rename_flags(std::vector<std::string>(argv + 1, argv + argc), renames);
        std::reverse(args.begin(), args.end());  // CLI11 takes them last-first
        try {
            app.parse(args);
        } catch (const CLI::ExtrasError& e) {
            const std::string better = explain_unknown_flag(app, argc, argv, algo);
            if (better.empty()) throw;
            throw std::invalid_argument(better);
        }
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
