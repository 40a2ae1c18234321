// Each agent learns Hopper through `acerac train` with its configs/Hopper.ini (SAC: its
// zoo-gaussian set), on seeds 0 and 1 side by side (check_learns_hopper: on each seed the mean of
// the last three evaluations, 5 deterministic episodes every 10k steps, beats 1100; standing still
// for the 1000 steps of an episode earns up to about 1020, cli_training.h). Hidden behind [.slow]:
// a check takes 5 minutes (PPO) to about 4 hours (ACER) on 2 cores. Each budget is one at which
// both seeds were seen to hop (the measured figures below and in the README's Hopper table). Run:
// build/release/tests/learning/test_learning "[hopper]"
#include <catch2/catch.hpp>

#include "tests/learning/cli_training.h"

// The paper's settings. Seeds 0 and 1: 1183 and 1538 (evaluations at 80k-100k: 1522, 1444, 584
// and 1506, 1502, 1606; seed 1 scored 192, 560, 176 at 40k-60k). Seed 0 passes by 83, with one
// fallen evaluation (584) among its three. About 30 minutes.
TEST_CASE("ACERAC learns Hopper in 100k steps on two seeds", "[.slow][hopper][acerac]") {
    acerac::testing::check_learns_hopper("acerac", 100000);
}

// The paper's settings (KL stop after each epoch). Seeds 0 and 1: 1461 and 2030. PPO on Hopper is
// bimodal over seeds early on: at 300k the same runs averaged 983 and 2007 (seed 0 scored 217-825
// from 60k to 290k before it hopped), hence 500k; about 5 minutes per seed.
TEST_CASE("PPO learns Hopper in 500k steps on two seeds", "[.slow][hopper][ppo]") {
    acerac::testing::check_learns_hopper("ppo", 500000);
}

// The zoo's settings. Seeds 0 and 1: 1373 and 1835 (single evaluations swing: seed 0 once scored
// 880 at 50k, 1416 at 60k, 867, 1080, 654, then 2385 at 100k).
TEST_CASE("TD3 learns Hopper in 100k steps on two seeds", "[.slow][hopper][td3]") {
    acerac::testing::check_learns_hopper("td3", 100000);
}

// The zoo's settings (--config-set zoo-gaussian, docs/baselines.md#sac-with-the-zoos-settings): SAC
// stood still with the paper's Table 3 (configs/Hopper.ini; seed 0 about 900 at 60k-90k) and
// RLlib's (--config-set rllib; 777-923 at 20k-60k). Seeds 0 and 1: 1953 and 2408 (seed 0 fell
// after 85-181 steps until it hopped at 120k: 1934, 1987, 1826, 2045; seed 1 hopped at 60k),
// measured before the set took the zoo's step-size decay and 8-step cadence; experiments/zoo.sh's
// sac_white runs are these two with them. ~1 hour.
TEST_CASE("SAC learns Hopper in 150k steps on two seeds", "[.slow][hopper][sac]") {
    acerac::testing::check_learns_hopper("sac", 150000, "--config-set zoo-gaussian");
}

// The paper's settings, which the release ran (docs/baselines.md#acer). Seeds 0 and 1: 2036 and
// 1746 (evaluations at 480k-500k: 2028, 2090, 1989 and 1687, 1778, 1773). Both stood at about 1020
// for long: seed 0 from 40k to 160k (then 1044-1748 to 370k, about 2000 from 380k); seed 1 from 70k
// to 270k, then fell (158-949 from 280k to 380k) and hopped from 390k (1440). Hence 500k, 3.8
// hours with the two seeds side by side.
TEST_CASE("ACER learns Hopper in 500k steps on two seeds", "[.slow][hopper][acer]") {
    acerac::testing::check_learns_hopper("acer", 500000);
}
