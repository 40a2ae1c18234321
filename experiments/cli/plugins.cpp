#include "experiments/cli/plugins.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include "acerac/core/agent/agent.h"
#include "acerac/core/env/env_registry.h"

namespace fs = std::filesystem;

namespace acerac::cli {

std::vector<std::string> plugin_paths(int argc, char** argv) {
    std::vector<std::string> paths;
    const std::string flag = "--plugin";
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == flag && i + 1 < argc) {
            paths.push_back(argv[++i]);
        } else if (arg.rfind(flag + "=", 0) == 0) {
            paths.push_back(arg.substr(flag.size() + 1));
        }
    }
    if (const char* list = std::getenv("ACERAC_PLUGINS")) {
        std::stringstream entries(list);
        for (std::string entry; std::getline(entries, entry, ':');)
            if (!entry.empty()) paths.push_back(entry);
    }
    return paths;
}

void load_plugins(const std::vector<std::string>& paths) {
    for (const std::string& path : paths) {
        // A bare file name would be searched for on the library path; the user means this file.
        std::error_code error;
        if (!fs::is_regular_file(path, error)) {
            throw std::invalid_argument("--plugin: no such file '" + path + "'");
        }
        const std::string absolute = fs::absolute(path).string();
        // Named twice (--plugin and $ACERAC_PLUGINS): its registrations happened once.
        static std::set<std::string> loaded;
        if (!loaded.insert(fs::weakly_canonical(absolute).string()).second) continue;
        const size_t before = agent_registry().names().size() + env_registry().names().size();
        // RTLD_GLOBAL: a plugin's own typeinfo must match the program's for its registrations.
        if (dlopen(absolute.c_str(), RTLD_NOW | RTLD_GLOBAL) == nullptr) {
            throw std::invalid_argument("--plugin '" + path + "' cannot be loaded: " + dlerror());
        }
        if (agent_registry().names().size() + env_registry().names().size() == before) {
            throw std::invalid_argument(
                "--plugin '" + path +
                "' registers no algorithm and no env (build it with acerac_add_plugin(): "
                "docs/extending.md#out-of-tree-plugins)");
        }
    }
}

void add_plugin_option(CLI::App& app) {
    // Loaded by load_plugins() before parsing; parsing only has to accept the flag.
    static std::vector<std::string> parsed;
    app.add_option("--plugin", parsed,
                   "shared library adding algorithms or envs, built with acerac_add_plugin() "
                   "(repeatable; also $ACERAC_PLUGINS, colon-separated)")
        ->configurable(false);
    // Options of the program are also accepted after the subcommand's name.
    app.fallthrough();
}

}  // namespace acerac::cli
