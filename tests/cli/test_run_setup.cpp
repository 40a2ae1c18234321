// The core's run setup (acerac/core/run/run_setup.h) as a library user meets it: a run set up at
// --time-scale 3 through the library resolves to the configuration `acerac train --time-scale 3`
// writes, and that configuration is rescaled by the options' time meanings.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "acerac/core/base/strings.h"
#include "acerac/core/run/run_setup.h"

namespace fs = std::filesystem;

namespace {

// The `key = value` lines of a config.ini text.
std::map<std::string, std::string> config_values(const std::string& text) {
    std::map<std::string, std::string> values;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        const auto eq = line.find(" = ");
        if (line.empty() || line[0] == '#' || eq == std::string::npos) continue;
        values[line.substr(0, eq)] = line.substr(eq + 3);
    }
    return values;
}

std::string library_config(const std::string& algo, int64_t time_scale,
                           const std::map<std::string, int64_t>& explicit_counts = {},
                           bool per_env_defaults = false) {
    acerac::RunSpec spec;
    spec.algo = algo;
    spec.env = "Hopper";  // a Bullet env: Pendulum has no time scale
    spec.per_env_defaults = per_env_defaults;
    spec.options.time_scale(time_scale);
    for (const auto& [field, value] : explicit_counts) {
        REQUIRE(field == "eval_every");  // the one this test sets by hand
        spec.options.eval_every(value);
        spec.explicit_fields.insert(field);
    }
    acerac::RunSetup setup(std::move(spec));
    return setup.config_ini("");
}

// `acerac train ... --print-config` without per-env defaults (an empty $ACERAC_CONFIG_DIR), as a
// library user who reads no config file gets; with per_env_defaults, the algorithm's own.
std::string cli_config(const std::string& algo, const std::string& flags,
                       bool per_env_defaults = false) {
    const fs::path empty =
        fs::temp_directory_path() / ("acerac_no_configs_" + std::to_string(::getpid()));
    fs::create_directories(empty);
    const std::string command = (per_env_defaults ? "" : "ACERAC_CONFIG_DIR=" + empty.string()) +
                                " " ACERAC_CLI + std::string(" train --algo ") + algo +
                                " --env Hopper " + flags + " --print-config 2>/dev/null";
    std::string out;
    FILE* pipe = ::popen(command.c_str(), "r");
    REQUIRE(pipe != nullptr);
    char buffer[4096];
    for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
    CHECK(::pclose(pipe) == 0);
    fs::remove_all(empty);
    return out;
}

}  // namespace

TEST_CASE("a run set up through the library at --time-scale 3 resolves as acerac train does",
          "[run_setup]") {
    for (const std::string algo : {"acerac", "sac", "ppo"}) {
        INFO(algo);
        const auto at_1 = config_values(library_config(algo, 1));
        const auto at_3 = config_values(library_config(algo, 3));
        CHECK(at_3 == config_values(cli_config(algo, "--time-scale 3")));
        // Rescaled by time meaning, against the K = 1 values: γ^(1/3), step counts ×3.
        const double gamma = std::stod(at_1.at("gamma"));
        CHECK(std::stod(at_3.at("gamma")) == Approx(std::pow(gamma, 1.0 / 3.0)).epsilon(1e-12));
        CHECK(std::stoll(at_3.at("eval-every")) == 3 * std::stoll(at_1.at("eval-every")));
        CHECK(at_3.at("rescale-for-time-scale") == "false");  // read back, it is not rescaled again
        CHECK(at_1.at("time-scale") == "1");
        if (algo == "acerac") {
            CHECK(std::stoll(at_3.at("window-length")) == 3 * std::stoll(at_1.at("window-length")));
        }
    }
}

TEST_CASE("the library reads the per-env defaults and config sets as acerac train does",
          "[run_setup]") {
    // SAC's Hopper.ini and PPO's rllib set change options away from the defaults.
    auto library = [](const std::string& algo, const std::string& set) {
        acerac::RunSpec spec;
        spec.algo = algo;
        spec.env = "Hopper";
        spec.config_set = set;
        spec.options.time_scale(3);
        acerac::RunSetup setup(std::move(spec));
        CHECK(!setup.defaults_path().empty());
        return config_values(setup.config_ini(""));
    };
    const auto sac = library("sac", "");
    CHECK(sac == config_values(cli_config("sac", "--time-scale 3", true)));
    CHECK(sac != config_values(library_config("sac", 3)));  // the file did change something
    const auto ppo = library("ppo", "rllib");
    CHECK(ppo == config_values(cli_config("ppo", "--time-scale 3 --config-set rllib", true)));
    CHECK(ppo != config_values(library_config("ppo", 3)));
}

TEST_CASE("a --config file through the library: under explicit options, errors name the file",
          "[run_setup]") {
    const fs::path dir =
        fs::temp_directory_path() / ("acerac_run_setup_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string path = (dir / "my.ini").string();
    {
        std::FILE* f = std::fopen(path.c_str(), "w");
        REQUIRE(f != nullptr);
        std::fputs("algo = sac\nenv = Pendulum\nsteps = 3000\nseed = 5\ngamma = 0.9\n", f);
        std::fclose(f);
    }
    acerac::RunSpec spec;
    spec.config_file = path;  // names the algorithm and env itself
    spec.options.seed(8);
    spec.explicit_fields.insert("seed");
    acerac::RunSetup setup(std::move(spec));
    CHECK(setup.algo() == "sac");
    CHECK(setup.env() == "Pendulum");
    CHECK(setup.options().steps() == 3000);
    CHECK(setup.options().seed() == 8);  // explicit wins over the file
    CHECK(config_values(setup.config_ini("")).at("gamma") == "0.9");

    acerac::RunSpec bad;
    bad.config_file = path;
    bad.options.steps(-1);  // not explicit: the file's 3000 replaces it
    CHECK_NOTHROW(acerac::RunSetup(std::move(bad)));
    std::FILE* f = std::fopen(path.c_str(), "a");
    std::fputs("tau = 7\n", f);  // SAC's Polyak rate must be in [0, 1]
    std::fclose(f);
    acerac::RunSpec worse;
    worse.config_file = path;
    CHECK_THROWS_WITH(acerac::RunSetup(std::move(worse)),
                      Catch::Contains("--tau") && Catch::Contains("(key 'tau' in " + path + ")"));
    acerac::RunSpec nameless;
    nameless.config_file = (dir / "none.ini").string();
    std::fclose(std::fopen(nameless.config_file.c_str(), "w"));
    CHECK_THROWS_WITH(
        acerac::RunSetup(std::move(nameless)),
        Catch::Contains("--algo is required") && Catch::Contains("(the file is empty)"));
    fs::remove_all(dir);
}

TEST_CASE("options set explicitly keep their values at --time-scale 3, in the library and the CLI",
          "[run_setup]") {
    const auto lib = config_values(library_config("acerac", 3, {{"eval_every", 1234}}));
    CHECK(lib.at("eval-every") == "1234");
    CHECK(lib == config_values(cli_config("acerac", "--time-scale 3 --eval-every 1234")));
}

TEST_CASE("the library's run setup refuses bad values with the CLI's words", "[run_setup]") {
    acerac::RunSpec spec;
    spec.algo = "SAC";  // names in any case, as the CLI takes them
    spec.env = "pendulum";
    spec.options.eval_episodes(0);
    CHECK_THROWS_WITH(acerac::RunSetup(std::move(spec)), Catch::Contains("--eval-episodes"));
    acerac::RunSpec unknown;
    unknown.algo = "sac";
    unknown.env = "Pendulumm";
    CHECK_THROWS_WITH(acerac::RunSetup(std::move(unknown)), Catch::Contains("Pendulum"));
    acerac::RunSpec named;
    named.algo = "SAC";
    named.env = "pendulum";
    acerac::RunSetup setup(std::move(named));
    CHECK(setup.algo() == "sac");
    CHECK(setup.env() == "Pendulum");
}
