// The `acerac` subcommands. Each add_*_command registers its flags and a callback on app; the
// callbacks throw std::invalid_argument / std::runtime_error for bad input, which main() turns
// into one line on stderr and exit code 2.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>
#include <vector>

namespace acerac {
class AgentFactory;
struct TrainOptions;
}  // namespace acerac

namespace acerac::cli {

void add_algos_command(CLI::App& app);
void add_envs_command(CLI::App& app);
void add_rollout_command(CLI::App& app);
void add_replay_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
// plot, sweep, report and compare-noise: the Python tools, installed with the program. They are
// listed in the program's help; is_tool_command(argv[1]) hands the rest of the command line to
// run_tool_command, which runs the tool in this process's place (its exit code is the program's)
// or returns 2 after one line on stderr when the tool cannot be run.
void add_tool_commands(CLI::App& app);
bool is_tool_command(const std::string& command);
int run_tool_command(const std::string& command, const std::vector<std::string>& args);
// The algorithm named by --algo in argv (or the --config file) is looked up before parsing so
// that its options become flags of `train`.
void add_train_command(CLI::App& app, const std::string& algo_from_argv);
// Binds the training-loop options and an algorithm's options as --kebab-case flags of app.
void bind_options(CLI::App* app, TrainOptions& options, AgentFactory& factory);
// Old option names → current names of the training loop's and (when given) an algorithm's
// options (snake_case).
std::map<std::string, std::string> renamed_options(TrainOptions& options, AgentFactory* factory);

// The whole command line (argv[0] is the program): parses it, runs the subcommand and returns
// the exit code, after one "error: ..." line on stderr for bad input (2) or a failed run (1).
int run_command_line(int argc, char** argv);

// Exit code set by a command that finished without an error but not normally (interrupted).
int& exit_code();
// Value of `--name X` or `--name=X` in argv, or "" when absent.
std::string scan_flag(int argc, char** argv, const std::string& name);

}  // namespace acerac::cli
