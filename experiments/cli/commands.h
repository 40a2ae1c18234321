// The `acerac` subcommands. Each add_*_command registers its flags and a callback on app; the
// callbacks throw std::invalid_argument / std::runtime_error for bad input, which main() turns
// into one line on stderr and exit code 2.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>

namespace acerac {
class AgentFactory;
struct TrainOptions;
}  // namespace acerac

namespace acerac::cli {

void add_envs_command(CLI::App& app);
void add_rollout_command(CLI::App& app);
void add_replay_command(CLI::App& app);
void add_evaluate_command(CLI::App& app);
// The algorithm named by --algo in argv is looked up before parsing so that its options become
// flags of `train`.
void add_train_command(CLI::App& app, const std::string& algo_from_argv,
                       const std::string& env_from_argv);
// Binds the training-loop options and an algorithm's options as --kebab-case flags of app.
void bind_options(CLI::App* app, TrainOptions& options, AgentFactory& factory);
// Sets every option of cmd that is still unset from a config file; throws std::invalid_argument
// naming the file and the key for unknown keys and bad values.
// When sources is given, records which file set each key.
void apply_config(CLI::App* cmd, const std::string& path,
                  std::map<std::string, std::string>* sources = nullptr);

// Exit code set by a command that finished without an error but not normally (interrupted).
int& exit_code();
// Folder of the per-algorithm, per-env default config files ($ACERAC_CONFIG_DIR overrides).
std::string config_dir();

// Value of `--name X` or `--name=X` in argv, or "" when absent.
std::string scan_flag(int argc, char** argv, const std::string& name);
// Value of `key = value` (quotes stripped) in an INI/TOML config file, or "" when absent. Throws
// std::runtime_error naming the file when it cannot be read.
std::string scan_config(const std::string& path, const std::string& key);

}  // namespace acerac::cli
