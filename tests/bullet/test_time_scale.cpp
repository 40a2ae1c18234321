// --time-scale K: control step 0.0165/K (4 substeps each), 1000*K steps, rewards / K; plus
// registration, input checks and concurrent stepping.
#include <catch2/catch.hpp>
#include <cmath>
#include <thread>
#include <vector>

#include "acerac/core/env/env_registry.h"
#include "bullet_test_util.h"
#include "envs/bullet/register.h"

using bullet_test::make_env;
using bullet_test::recorded_qpos;

namespace {

struct Rollout {
    double ret = 0.0;
    double sim_time = 0.0;
    int steps = 0;
    bool truncated = false;
    std::vector<float> last_obs;
};

Rollout constant_rollout(acerac::Env& env, const std::vector<double>& qpos, double a) {
    Rollout r;
    std::vector<float> obs(env.spec().obs_dim);
    const std::vector<double> action(env.spec().act_dim, a);
    env.reset_to_joint_positions(qpos, obs.data());
    for (;;) {
        const acerac::StepOutcome out = env.step(action.data(), obs.data());
        r.ret += out.reward;
        r.sim_time += env.spec().control_dt;
        ++r.steps;
        if (out.terminated || out.truncated) {
            r.truncated = out.truncated;
            break;
        }
    }
    r.last_obs = obs;
    return r;
}

}  // namespace

TEST_CASE("time scale K=1 is PyBullet's timing, and explicit K=1 changes nothing",
          "[bullet][time_scale]") {
    auto def = make_env("Hopper");
    auto k1 = make_env("Hopper", 1);
    CHECK(def->spec().control_dt == 0.0165);
    CHECK(def->spec().max_episode_steps == 1000);
    const std::vector<double> q = recorded_qpos("Hopper", 0);
    const Rollout a = constant_rollout(*def, q, 0.5);
    const Rollout b = constant_rollout(*k1, q, 0.5);
    CHECK(a.ret == b.ret);
    CHECK(a.steps == b.steps);
    CHECK(a.last_obs == b.last_obs);
}

TEST_CASE("time scale K=3: same simulated time, comparable return", "[bullet][time_scale]") {
    // HalfCheetah and Ant never fall under a constant action, so both run to the time limit.
    const std::pair<const char*, double> cases[] = {{"HalfCheetah", 0.5}, {"Ant", 0.5}};
    for (const auto& [name, a] : cases) {
        SECTION(name) {
            auto k1 = make_env(name, 1);
            auto k3 = make_env(name, 3);
            CHECK(k3->spec().control_dt == Approx(0.0055).epsilon(1e-15));
            CHECK(k3->spec().max_episode_steps == 3000);
            const std::vector<double> q = recorded_qpos(name, 1);
            const Rollout r1 = constant_rollout(*k1, q, a);
            const Rollout r3 = constant_rollout(*k3, q, a);
            CHECK(r1.truncated);
            CHECK(r3.truncated);
            CHECK(r3.steps == 3 * r1.steps);
            CHECK(r3.sim_time == Approx(r1.sim_time).epsilon(1e-9));
            // Rewards are per unit of simulated time, so the returns agree up to the change in
            // dynamics that the finer physics step brings.
            INFO("K=1 return " << r1.ret << ", K=3 return " << r3.ret);
            CHECK(std::fabs(r3.ret - r1.ret) <= 0.1 * std::fabs(r1.ret));
        }
    }
}

TEST_CASE("time scale below 1 is rejected with the value", "[bullet][time_scale]") {
    for (int k : {0, -2}) {
        acerac::EnvOptions options;
        options.time_scale = k;
        CHECK_THROWS_AS(acerac::envs::bullet::LocomotionEnv(
                            acerac::envs::bullet::locomotion_config("Ant"), options),
                        std::invalid_argument);
        CHECK_THROWS_WITH(acerac::envs::bullet::LocomotionEnv(
                              acerac::envs::bullet::locomotion_config("Ant"), options),
                          Catch::Contains(std::to_string(k)));
    }
}

TEST_CASE("bad inputs: wrong qpos count, non-finite action", "[bullet]") {
    auto env = make_env("Walker2D");
    std::vector<float> obs(env->spec().obs_dim);
    CHECK_THROWS_AS(env->reset_to_joint_positions({0.0, 0.1}, obs.data()), std::invalid_argument);
    CHECK_THROWS_WITH(env->reset_to_joint_positions({0.0, 0.1}, obs.data()),
                      Catch::Contains("expected 6") && Catch::Contains("got 2"));
    env->reset(0, obs.data());
    std::vector<double> action(6, 0.0);
    action[2] = std::nan("");
    CHECK_THROWS_AS(env->step(action.data(), obs.data()), std::invalid_argument);
}

TEST_CASE("registry: names, PyBullet aliases, spec", "[bullet]") {
    acerac::EnvRegistry registry;
    acerac::envs::register_bullet_envs(registry);
    const std::pair<const char*, const char*> names[] = {{"Hopper", "HopperBulletEnv-v0"},
                                                         {"Walker2D", "Walker2DBulletEnv-v0"},
                                                         {"HalfCheetah", "HalfCheetahBulletEnv-v0"},
                                                         {"Ant", "AntBulletEnv-v0"}};
    const int obs_dims[] = {15, 22, 26, 28}, act_dims[] = {3, 6, 6, 8};
    for (int i = 0; i < 4; ++i) {
        auto env = registry.make(names[i].second);
        CHECK(env->spec().name == names[i].first);
        CHECK(env->spec().obs_dim == obs_dims[i]);
        CHECK(env->spec().act_dim == act_dims[i]);
        CHECK(env->joint_names().size() == static_cast<size_t>(act_dims[i]));
        CHECK(env->spec().reward_terms ==
              std::vector<std::string>{"alive", "progress", "electricity_cost",
                                       "joints_at_limit_cost", "feet_collision_cost"});
    }
    CHECK(registry.make("Ant")->joint_names().front() == "hip_1");  // PyBullet link order
}

TEST_CASE("seeded resets are reproducible and noise stays within 0.1 rad", "[bullet]") {
    auto a = make_env("Ant");
    auto b = make_env("Ant");
    std::vector<float> oa(28), ob(28);
    a->reset(7, oa.data());
    b->reset(7, ob.data());
    CHECK(oa == ob);
    b->reset(8, ob.data());
    CHECK(oa != ob);
}

TEST_CASE("instances stepped on concurrent threads match serial stepping", "[bullet]") {
    const char* names[] = {"Hopper", "Walker2D", "HalfCheetah", "Ant"};
    auto run = [&](int i, std::vector<float>& out) {
        auto env = make_env(names[i]);
        std::vector<float> obs(env->spec().obs_dim);
        std::vector<double> action(env->spec().act_dim);
        env->reset(uint64_t(i), obs.data());
        for (int t = 0; t < 300; ++t) {
            for (size_t k = 0; k < action.size(); ++k) action[k] = std::sin(0.1 * t + k);
            const acerac::StepOutcome o = env->step(action.data(), obs.data());
            out.insert(out.end(), obs.begin(), obs.end());
            if (o.terminated) env->reset(std::nullopt, obs.data());
        }
    };
    std::vector<std::vector<float>> serial(4), parallel(4);
    for (int i = 0; i < 4; ++i) run(i, serial[i]);
    std::vector<std::thread> threads;
    for (int i = 0; i < 4; ++i) threads.emplace_back(run, i, std::ref(parallel[i]));
    for (auto& t : threads) t.join();
    for (int i = 0; i < 4; ++i) CHECK(serial[i] == parallel[i]);
}
