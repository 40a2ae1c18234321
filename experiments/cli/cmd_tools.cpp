// `acerac plot | sweep | report | compare-noise ARGS...`: the Python tools of scripts/, run with
// ARGS as given. An installed program runs its own copies in <prefix>/share/acerac/scripts, with
// the published results in <prefix>/share/acerac/published; a program in the build tree runs the
// source tree's (docs/usage.md#the-tools). The tool is told which program it came from
// (ACERAC_BIN: sweep's and compare-noise's default binary) and where the published results are
// (ACERAC_PUBLISHED_DIR: plot's and report's --published-dir default).
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "acerac/core/base/install_dirs.h"
#include "experiments/cli/commands.h"

namespace acerac::cli {

namespace {

struct Tool {
    const char* command;
    const char* script;
    const char* description;
};

constexpr Tool kTools[] = {
    {"plot", "plot",
     "learning curves and smoothness plots of a run, a sweep or any folder of runs"},
    {"sweep", "sweep", "train a grid of algorithms x envs x seeds, a run per core, resumable"},
    {"report", "report", "one self-contained HTML report of a folder of runs"},
    {"compare-noise", "compare_noise", "the exploration noises compared on one algorithm and env"},
};

[[noreturn]] void run_tool(const Tool& tool, const std::vector<std::string>& args) {
    const std::string dir = shipped_data_dir("scripts", ACERAC_SCRIPTS_SOURCE_DIR);
    const std::string script = dir + "/" + tool.script;
    setenv("ACERAC_BIN", executable_path().c_str(), 1);
    setenv("ACERAC_PUBLISHED_DIR",
           shipped_data_dir("published", ACERAC_PUBLISHED_SOURCE_DIR).c_str(), 1);
    std::vector<char*> argv{const_cast<char*>(script.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(script.c_str(), argv.data());
    throw std::runtime_error(std::string(tool.command) + ": cannot run " + script + ": " +
                             std::strerror(errno));
}

}  // namespace

const Tool* find_tool(const std::string& command) {
    for (const Tool& tool : kTools) {
        if (command == tool.command) return &tool;
    }
    return nullptr;
}

bool is_tool_command(const std::string& command) { return find_tool(command) != nullptr; }

int run_tool_command(const std::string& command, const std::vector<std::string>& args) {
    try {
        run_tool(*find_tool(command), args);
    } catch (const std::runtime_error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
    }
    return 2;
}

void add_tool_commands(CLI::App& app) {
    // Listed in the program's help; run_command_line hands these commands to the tool before
    // CLI11 parses anything, so that every argument, --help included, is the tool's.
    for (const Tool& tool : kTools) {
        CLI::App* cmd =
            app.add_subcommand(tool.command, std::string(tool.description) + " (`acerac " +
                                                 tool.command + " --help`: the tool's own help)");
        cmd->allow_extras();
        cmd->callback([name = std::string(tool.command)] {  // only after other arguments
            throw std::invalid_argument("acerac " + name + " takes no --plugin: write `acerac " +
                                        name + " ARGS...`, the tool's arguments after its name");
        });
    }
}

}  // namespace acerac::cli
