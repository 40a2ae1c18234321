// Steady-state env steps must not allocate. This binary replaces malloc with a counting wrapper
// around glibc's (Bullet allocates through malloc), so it is kept apart from the other tests.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstddef>
#include <vector>

#include "envs/bullet/locomotion_env.h"

extern "C" void* __libc_malloc(size_t size);
namespace {
std::atomic<long> g_mallocs{0};
}
extern "C" void* malloc(size_t size) {
    g_mallocs.fetch_add(1, std::memory_order_relaxed);
    return __libc_malloc(size);
}

TEST_CASE("env steps and resets do not allocate once warmed up", "[bullet][alloc]") {
    for (const auto& config : acerac::envs::bullet::locomotion_configs()) {
        SECTION(config.name) {
            const long at_start = g_mallocs.load();
            acerac::envs::bullet::LocomotionEnv env(config);
            REQUIRE(g_mallocs.load() > at_start);  // the counting hook is active
            std::vector<float> obs(env.spec().obs_dim);
            std::vector<double> action(env.spec().act_dim, 0.3);
            std::vector<double> terms(5);
            auto run = [&](int steps) {
                for (int t = 0; t < steps; ++t) {
                    action[0] = (t % 7) / 7.0 - 0.5;
                    if (env.step(action.data(), obs.data(), terms.data()).terminated) {
                        env.reset(std::nullopt, obs.data());
                    }
                }
            };
            env.reset(1, obs.data());
            run(300);  // lets Bullet's internal arrays reach their working sizes
            const long before = g_mallocs.load();
            run(300);
            CHECK(g_mallocs.load() - before == 0);
        }
    }
}
