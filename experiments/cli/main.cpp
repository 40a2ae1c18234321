// acerac: the command-line entry point (train, evaluate, rollout, replay, envs).
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <fstream>
#include <stdexcept>

#include "experiments/cli/commands.h"
#include "experiments/registrations.h"

int main(int argc, char** argv) {
    // glibc would mmap/munmap every tensor >= 128 KiB; page faults dominate an update in these VMs
    // (perf-notes: 3x slower). Keep large blocks in the heap instead.
    mallopt(M_MMAP_THRESHOLD, 256 << 20);
    mallopt(M_TRIM_THRESHOLD, 512 << 20);

    acerac::register_builtin();
    CLI::App app{"acerac: reinforcement learning with autocorrelated actions (ACERAC)\n"};
    app.require_subcommand(1);
    app.set_help_all_flag("--help-all", "help for every subcommand");
    try {
        acerac::cli::add_envs_command(app);
        acerac::cli::add_rollout_command(app);
        acerac::cli::add_replay_command(app);
        acerac::cli::add_evaluate_command(app);
        // train's flags depend on the algorithm, so --algo and --env are looked up before
        // parsing, on the command line or else in the --config file.
        std::string config = acerac::cli::scan_flag(argc, argv, "--config");
        const std::string resume = acerac::cli::scan_flag(argc, argv, "--resume");
        if (config.empty() && !resume.empty()) {
            config = resume + "/config.ini";
            if (!std::ifstream(config)) {
                throw std::invalid_argument("--resume: '" + resume +
                                            "' is not a run folder (no config.ini)");
            }
        }
        if (!config.empty()) acerac::cli::scan_config(config, "algo");  // unreadable → error
        auto pre_scan = [&](const std::string& name) {
            std::string value = acerac::cli::scan_flag(argc, argv, "--" + name);
            return value.empty() && !config.empty() ? acerac::cli::scan_config(config, name)
                                                    : value;
        };
        acerac::cli::add_train_command(app, pre_scan("algo"), pre_scan("env"));
        app.parse(argc, argv);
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
