// Every integer option of every command, given values no check should let through, as whole
// command lines run in-process: each must end with exit 2 and one error line naming the flag, or
// be accepted (exit 0) — never a crash, an internal error or a stack trace. The flags are read
// from the commands themselves, so a new option is covered without touching this file. The memory
// budget is told it has 2 GiB, so a size that skips the budget shows as an allocation failure.
#include <fcntl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "experiments/cli/commands.h"
#include "robust_test_util.h"

namespace {

// The INT-typed flags of a subcommand as `acerac` builds it for this algorithm.
std::set<std::string> int_flags(const std::string& command, const std::string& algo) {
    CLI::App app;
    acerac::cli::add_rollout_command(app);
    acerac::cli::add_replay_command(app);
    acerac::cli::add_evaluate_command(app);
    acerac::cli::add_train_command(app, algo);
    std::set<std::string> flags;
    for (const CLI::Option* opt : app.get_subcommand(command)->get_options()) {
        if (opt->get_type_name() == "INT" && !opt->get_lnames().empty())
            flags.insert("--" + opt->get_lnames().front());
    }
    return flags;
}

// Values past every limit, at every boundary of int32/int64, and not plain decimal.
const std::vector<std::string> kValues = {"12345678901234567890123",
                                          "9223372036854775808",
                                          "9223372036854775807",
                                          "1000000000000000000",
                                          "4294967297",
                                          "2147483648",
                                          "-1",
                                          "-9223372036854775809",
                                          "010",
                                          "0x10",
                                          "1e3"};

// Judges one command line; returns what was wrong ("" when nothing).
std::string judge(const robust_test::Outcome& o, const std::string& flag,
                  const std::string& value) {
    std::string why;
    if (o.exit_code != 0 && o.exit_code != 2) why += " exit " + std::to_string(o.exit_code);
    if (o.errors.size() > 1) why += " " + std::to_string(o.errors.size()) + " stderr lines";
    for (const auto& line : o.errors)
        if (line.find("internal error") != std::string::npos) why += " internal error";
    // The message names the flag and the value as given ("010" may be read as 10), unless the
    // flag itself is out of place ("--width needs something to film").
    const std::string first = o.errors.empty() ? "" : o.errors[0];
    if (o.exit_code == 2 && first.find(flag) == std::string::npos)
        why += " message without " + flag;
    if (o.exit_code == 2 && value != "010" && first.find(flag + " needs ") == std::string::npos &&
        first.find(value) == std::string::npos)
        why += " message without " + value;
    if (!why.empty() && !o.errors.empty()) why += ": " + o.errors[0];
    return why;
}

}  // namespace

TEST_CASE("integer options: every flag of every command refuses impossible values in one line",
          "[robust][cli]") {
    robust_test::TempDir dir;
    setenv("ACERAC_AVAILABLE_MEMORY", "2147483648", 1);
    const std::string scratch = dir.path + "/stderr";
    std::vector<std::string> failures;
    int tried = 0;
    auto check = [&](std::vector<std::string> args, const std::string& flag,
                     const std::string& value) {
        ++tried;
        const std::string why = judge(robust_test::run_cli(args, scratch), flag, value);
        if (!why.empty()) {
            std::string line;
            for (const auto& a : args) line += a + " ";
            failures.push_back(line + "->" + why);
        }
    };

    const std::set<std::string> common = int_flags("train", "random");
    for (const std::string& algo : acerac::agent_registry().names()) {
        const bool takes_pink = robust_test::run_cli({"train", "--algo", algo, "--env", "Pendulum",
                                                      "--noise", "pink", "--dry-run"},
                                                     scratch)
                                    .exit_code == 0;
        for (const std::string& flag : int_flags("train", algo)) {
            if (algo != "random" && common.count(flag)) continue;  // tried once, with random
            for (const std::string& v : kValues) {
                check({"train", "--algo", algo, "--env", "Pendulum", flag, v, "--dry-run"}, flag,
                      v);
                // Flags that matter only with another: the colored noise's chunk, the per-env
                // product of an update's gradient steps.
                if (flag == "--noise-chunk" && takes_pink)
                    check({"train", "--algo", algo, "--env", "Pendulum", "--noise", "pink", flag, v,
                           "--dry-run"},
                          flag, v);
                if (flag == "--gradient-steps")
                    check({"train", "--algo", algo, "--env", "Pendulum", "--num-envs", "4", flag, v,
                           "--dry-run"},
                          flag, v);
            }
        }
    }

    // A run to evaluate and actions to replay, so only the flag under test can be wrong.
    REQUIRE(robust_test::run_cli(
                {"train", "--algo", "random", "--env", "Pendulum", "--steps", "400", "--eval-every",
                 "200", "--eval-episodes", "1", "--run-dir", dir.path + "/run"},
                scratch)
                .exit_code == 0);
    robust_test::write(dir.path + "/actions.csv", "a_0\n0.5\n-0.5\n");
    const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
        {"evaluate", {"evaluate", "--run-dir", dir.path + "/run", "--episodes", "1"}},
        {"rollout", {"rollout", "--env", "Pendulum"}},
        {"replay",
         {"replay", "--env", "Pendulum", "--qpos=0", "--actions", dir.path + "/actions.csv"}}};
    for (const auto& [command, base] : commands) {
        for (const std::string& flag : int_flags(command, "")) {
            // evaluate streams its rows, so a huge valid --episodes runs for ages: the shell test
            // (robust_cli) times it instead.
            if (command == "evaluate" && flag == "--episodes") continue;
            for (const std::string& v : kValues) {
                std::vector<std::string> args = base;
                args.push_back(flag);
                args.push_back(v);
                check(args, flag, v);
            }
        }
    }
    unsetenv("ACERAC_AVAILABLE_MEMORY");
    INFO(tried << " command lines");
    for (const auto& f : failures) UNSCOPED_INFO(f);
    if (!failures.empty()) std::fprintf(stderr, "%zu of %d failed\n", failures.size(), tried);
    CHECK(failures.empty());
    CHECK(tried > 200);
}
