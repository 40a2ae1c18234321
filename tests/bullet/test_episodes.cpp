// Constant-action episodes (+0.5 on every joint, seeds 0..4 on one reused instance, as
// recorded with PyBullet): lengths, returns and per-component sums.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "bullet_test_util.h"

using bullet_test::Csv;
using bullet_test::make_env;
using bullet_test::read_csv;
using bullet_test::recorded_qpos;

TEST_CASE("constant-0.5 episodes have PyBullet's lengths and returns", "[bullet][parity]") {
    for (const char* name : {"Hopper", "Walker2D", "HalfCheetah", "Ant"}) {
        SECTION(name) {
            auto env = make_env(name);
            const Csv rec = read_csv(name, "const05_episodes.csv");
            REQUIRE(rec.rows.size() == 5);
            const char* sums[] = {"sum_alive", "sum_progress", "sum_electricity_cost",
                                  "sum_joints_at_limit_cost", "sum_feet_collision_cost"};
            std::vector<float> obs(env->spec().obs_dim);
            const std::vector<double> action(env->spec().act_dim, 0.5);
            std::vector<double> terms(5);
            for (size_t r = 0; r < rec.rows.size(); ++r) {
                const int seed = static_cast<int>(rec.value(r, "seed"));
                env->reset_to_joint_positions(recorded_qpos(name, seed), obs.data());
                double ret = 0.0;
                double term_sums[5] = {0, 0, 0, 0, 0};
                int length = 0;
                bool terminated = false;
                for (;;) {
                    const acerac::StepOutcome out =
                        env->step(action.data(), obs.data(), terms.data());
                    ++length;
                    ret += out.reward;
                    for (int k = 0; k < 5; ++k) term_sums[k] += terms[k];
                    terminated = out.terminated;
                    if (out.terminated || out.truncated) break;
                }
                INFO("seed " << seed);
                CHECK(length == static_cast<int>(rec.value(r, "length")));
                CHECK(terminated == (rec.value(r, "terminated") != 0));
                CHECK(ret == Approx(rec.value(r, "return")).margin(1e-6));
                for (int k = 0; k < 5; ++k) {
                    CHECK(term_sums[k] == Approx(rec.value(r, sums[k])).margin(1e-6));
                }
            }
        }
    }
}
