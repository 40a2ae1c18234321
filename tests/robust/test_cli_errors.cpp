// Errors that teach: a flag of another algorithm names its owner, a misspelt flag or name gets
// the closest valid one, and letter case is forgiven when only one name matches.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "acerac/core/base/strings.h"
#include "robust_test_util.h"

namespace {

// The one error line of `acerac ARGS...`, which must exit 2.
std::string error_of(const std::vector<std::string>& args, const std::string& scratch) {
    const robust_test::Outcome o = robust_test::run_cli(args, scratch);
    INFO(acerac::join(args, " "));
    CHECK(o.exit_code == 2);
    REQUIRE(o.errors.size() == 1);
    return o.errors[0];
}

}  // namespace

TEST_CASE("closest names: a typo's correction, nothing for a stranger, case when unambiguous",
          "[cli][strings]") {
    const std::vector<std::string> algos = {"acer", "acerac", "ppo", "random", "sac", "td3"};
    CHECK(acerac::closest_choice("acrac", algos) == "acerac");
    CHECK(acerac::closest_choice("sacc", algos) == "sac");
    CHECK(acerac::closest_choice("dqn", algos).empty());      // 3 edits from anything
    CHECK(acerac::closest_choice("a", algos).empty());        // 1 edit is half of "a"
    CHECK(acerac::closest_choice("ACERC", algos) == "acer");  // case ignored; acer is 1 away
    CHECK(acerac::case_insensitive_match("SAC", algos) == "sac");
    CHECK(acerac::case_insensitive_match("Sac", {"sac", "SAC"}).empty());  // ambiguous
    CHECK(acerac::did_you_mean("Hoper", {"Pendulum", "Hopper"}) == " (did you mean Hopper?)");
}

TEST_CASE("command-line errors that teach", "[robust][cli]") {
    robust_test::TempDir dir;
    const std::string scratch = dir.path + "/stderr";
    const std::vector<std::string> sac = {"train", "--algo", "sac", "--env", "Pendulum"};
    auto with = [&](std::vector<std::string> base, std::vector<std::string> more) {
        base.insert(base.end(), more.begin(), more.end());
        return base;
    };
    CHECK(error_of(with(sac, {"--window-length", "8", "--dry-run"}), scratch) ==
          "error: --window-length is an option of acerac, not of sac (acerac train --algo sac "
          "--help lists sac's)");
    CHECK(error_of(with(sac, {"--critic=value", "--dry-run"}), scratch) ==
          "error: --critic is an option of acerac, not of sac (acerac train --algo sac --help "
          "lists sac's)");
    CHECK(error_of({"train", "--env", "Pendulum", "--window-length", "8"}, scratch) ==
          "error: --window-length is an option of acerac (name the algorithm with --algo)");
    CHECK(error_of(with(sac, {"--lerning-starts", "8", "--dry-run"}), scratch) ==
          "error: unknown option --lerning-starts (did you mean --learning-starts?); acerac "
          "train --algo sac --help lists the options");
    CHECK(error_of(with(sac, {"--frobnicate", "3"}), scratch) ==
          "error: unknown option --frobnicate; acerac train --algo sac --help lists the options");
    CHECK(error_of({"rollout", "--env", "Pendulum", "--episdes", "2"}, scratch) ==
          "error: unknown option --episdes (did you mean --episodes?); acerac rollout --help "
          "lists the options");
    CHECK_THAT(error_of({"train", "--algo", "acrac", "--env", "Pendulum"}, scratch),
               Catch::StartsWith("error: unknown algorithm 'acrac' (did you mean acerac?)"));
    CHECK_THAT(error_of({"train", "--algo", "sac", "--env", "Hoper"}, scratch),
               Catch::StartsWith("error: unknown env 'Hoper' (did you mean Hopper?)"));

    // Letter case is forgiven, and the run records the names as registered.
    const std::string run = dir.path + "/run";
    REQUIRE(robust_test::run_cli({"train", "--algo", "SAC", "--env", "pendulum", "--steps", "200",
                                  "--eval-every", "200", "--eval-episodes", "1",
                                  "--learning-starts", "100", "--hidden", "8,8", "--run-dir", run},
                                 scratch)
                .exit_code == 0);
    const std::string config = robust_test::slurp(run + "/config.ini");
    CHECK(config.find("algo = \"sac\"") != std::string::npos);
    CHECK(config.find("env = \"Pendulum\"") != std::string::npos);
}
