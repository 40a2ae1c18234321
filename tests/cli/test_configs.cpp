// Every algorithm's per-env config files, config sets included, hold valid options under their
// current names, for envs that exist: read with the same reader and flag binding as `acerac train`.
#include <catch2/catch.hpp>
#include <filesystem>

#include "acerac/core/agent/agent.h"
#include "acerac/core/base/config_file.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/run_config.h"
#include "acerac/core/run/trainer.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"

namespace fs = std::filesystem;

TEST_CASE("every algorithm's config files are valid", "[configs]") {
    int files = 0;
    for (const auto& algo : acerac::agent_registry().names()) {
        const std::string dir = acerac::agent_registry().get(algo).config_dir;
        if (dir.empty() || !fs::is_directory(dir)) continue;
        // Config sets (--config-set NAME) are subfolders of the same files.
        for (const auto& entry : fs::recursive_directory_iterator(dir)) {
            if (entry.path().extension() != ".ini") continue;
            const std::string path = entry.path().string();
            INFO(path);
            ++files;
            CHECK(acerac::env_registry().contains(entry.path().stem().string()));
            acerac::TrainOptions options;
            auto factory = acerac::agent_registry().get(algo).make_factory();
            const acerac::ConfigFile file = acerac::read_config_file(path);
            const auto renames = acerac::cli::renamed_options(options, factory.get());
            for (const auto& e : file.entries) {
                INFO(e.key);
                CHECK(acerac::cli::current_key(e.key, renames) == e.key);  // no deprecated key
            }
            CHECK_NOTHROW(acerac::apply_config_files({file}, options, *factory));
            CHECK_NOTHROW(options.validate());
            CHECK_NOTHROW(factory->validate());
        }
    }
    CHECK(files >= 4);  // the configs were found at all
}

TEST_CASE("config reader: line numbers for malformed lines, lists, quotes, comments", "[configs]") {
    const auto f = acerac::parse_config(
        "# comment\n[train]\nsteps = 5  # trailing\nhidden = [64, 32]\nname = \"a # b\"\n"
        "flag = true\n",
        "x.ini");
    REQUIRE(f.entries.size() == 4);
    CHECK(f.value("steps") == "5");
    CHECK(f.find("hidden")->values == std::vector<std::string>{"64", "32"});
    CHECK(f.value("name") == "a # b");
    CHECK(f.find("flag")->line == 6);
    using Catch::Contains;
    CHECK_THROWS_WITH(acerac::parse_config("a = 1\nb\n", "x.ini"), Contains("x.ini:2"));
    CHECK_THROWS_WITH(acerac::parse_config("a = 1\na = 2\n", "x.ini"),
                      Contains("x.ini:2") && Contains("twice"));
    CHECK_THROWS_WITH(acerac::parse_config("a = \"open\n", "x.ini"), Contains("x.ini:1"));
    CHECK_THROWS_WITH(acerac::parse_config("a = [1, 2\n", "x.ini"), Contains("x.ini:1"));
    CHECK_THROWS_WITH(acerac::parse_config("[other]\n", "x.ini"), Contains("unknown section"));
    CHECK_THROWS_WITH(acerac::parse_config("= 3\n", "x.ini"), Contains("bad key"));
}
