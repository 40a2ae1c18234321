// Each algorithm on Hopper for 100k steps with the paper's settings (the default config files),
// through `acerac train`, next to the published curves in reference/results.md. Hidden behind
// [.slow]: one run takes 5-30 minutes on 2 cores.
#include <catch2/catch.hpp>

#include "tests/learning/cli_training.h"

namespace {

// Evaluates every 10k steps (5 deterministic episodes, as the paper) and checks the last one.
// A random policy scores about 20 on Hopper and the initial deterministic policies 10-100; the
// thresholds are well above that and well below the published figures at 0.1-0.25M steps.
void hopper_100k(const std::string& algo, double threshold) {
    const auto run = acerac::testing::train_with_cli(
        algo, "Hopper", 100000, "--seed 0 --eval-every 10000 --checkpoint-every 0");
    for (const auto& [step, ret] : run.evaluations) {
        WARN(algo << " Hopper eval @ " << step << ": " << ret);
    }
    WARN(algo << " Hopper: 100000 steps in " << run.seconds << " s");
    REQUIRE(run.evaluations.back().first == 100000);
    CHECK(run.evaluations.back().second > threshold);
}

}  // namespace

TEST_CASE("ACERAC learns Hopper in 100k steps (paper: 1880 at 0.25M)", "[.slow][hopper][acerac]") {
    // Standing still for 1000 steps scores about 1000 (the alive bonus); 1851 was reached here.
    hopper_100k("acerac", 1200);
}

// SAC stood (about 900) from 60k steps and scored 620 at 100k here.
TEST_CASE("SAC learns Hopper in 100k steps", "[.slow][hopper][sac]") { hopper_100k("sac", 400); }

// 865 here; 60 when the KL stop still fired at the first minibatch over the target.
TEST_CASE("PPO learns Hopper in 100k steps", "[.slow][hopper][ppo]") { hopper_100k("ppo", 500); }

// ACER stood (850-890) from 30k steps and scored 762 at 100k here.
TEST_CASE("ACER learns Hopper in 100k steps (paper: 1297 at 0.25M)", "[.slow][hopper][acer]") {
    hopper_100k("acer", 500);
}
