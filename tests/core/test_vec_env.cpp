// VecEnv contracts: seeding, SAME_STEP autoreset with the true final observation, truncation vs
// termination, action scaling, serial == threaded.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/vec_env.h"
#include "envs/classic/pendulum.h"
#include "toy_envs.h"

using acerac::StepBatch;
using acerac::VecEnv;
using acerac::testing::CountingEnv;

namespace {
std::unique_ptr<VecEnv> counting(int n, int max_steps, int terminate_at, int threads) {
    std::vector<std::unique_ptr<acerac::Env>> envs;
    for (int i = 0; i < n; ++i)
        envs.push_back(std::make_unique<CountingEnv>(max_steps, terminate_at));
    return std::make_unique<VecEnv>(std::move(envs), threads);
}
}  // namespace

TEST_CASE("VecEnv seeds env i with seed + i and marks episode starts", "[vec_env][contract]") {
    auto env = counting(3, 5, 0, 1);
    env->reset(100);
    auto obs = env->obs();
    for (int i = 0; i < 3; ++i) CHECK(obs[i][2].item<float>() == 100 + i);
    CHECK(env->episode_start().all().item<bool>());
    env->step(torch::zeros({3, 1}));
    CHECK_FALSE(env->episode_start().any().item<bool>());
}

TEST_CASE("Time-limited episode is truncated, not terminated, with its final obs",
          "[vec_env][contract]") {
    auto env = counting(2, 3, 0, 1);
    env->reset(0);
    for (int t = 1; t <= 3; ++t) {
        const StepBatch& b = env->step(torch::full({2, 1}, 0.5));
        CHECK(b.episode_start.all().item<bool>() == (t == 1));
        if (t < 3) {
            CHECK_FALSE(b.truncated.any().item<bool>());
            CHECK(b.next_obs[0][0].item<float>() == t);
            CHECK(env->obs()[0][0].item<float>() == t);
        } else {
            CHECK(b.truncated.all().item<bool>());
            CHECK_FALSE(b.terminated.any().item<bool>());
            // next_obs is the true final observation; obs() is already the new episode's first.
            CHECK(b.next_obs[0][0].item<float>() == 3);
            CHECK(env->obs()[0][0].item<float>() == 0);
            CHECK(env->obs()[0][1].item<float>() == 2);  // second episode of env 0
            CHECK(env->episode_start().all().item<bool>());
            // Episode statistics of the finished episode: reward = a + steps.
            CHECK(b.episode_return[0].item<double>() == Approx(0.5 * 3 + 1 + 2 + 3));
            CHECK(b.episode_length[0].item<int64_t>() == 3);
        }
    }
    const StepBatch& b = env->step(torch::zeros({2, 1}));
    CHECK(b.episode_start.all().item<bool>());  // s_t of this step began the new episode
    CHECK(b.obs[0][0].item<float>() == 0);
}

TEST_CASE("Termination at the time limit is reported as terminated only", "[vec_env][contract]") {
    auto env = counting(1, 4, 4, 1);
    env->reset(0);
    for (int t = 1; t < 4; ++t) env->step(torch::zeros({1, 1}));
    const StepBatch& b = env->step(torch::zeros({1, 1}));
    CHECK(b.terminated[0].item<bool>());
    CHECK_FALSE(b.truncated[0].item<bool>());
}

TEST_CASE("VecEnv maps normalised actions onto the env bounds and rejects NaN", "[vec_env]") {
    auto env = acerac::make_vec_env("Pendulum", {}, 1, 1);
    CHECK(env->to_env_action(0, 1.0) == 2.0);
    CHECK(env->to_env_action(0, -0.5) == -1.0);
    env->reset(0);
    CHECK_THROWS_WITH(env->step(torch::full({1, 1}, NAN)), Catch::Contains("non-finite action"));
    CHECK_THROWS(env->step(torch::zeros({2, 1})));
}

TEST_CASE("Serial and threaded VecEnv give identical results", "[vec_env][contract]") {
    for (const std::string& name : acerac::env_registry().names()) {
        INFO(name);
        auto serial = acerac::make_vec_env(name, {}, 5, 1);
        auto threaded = acerac::make_vec_env(name, {}, 5, 3);
        serial->reset(7);
        threaded->reset(7);
        torch::manual_seed(0);
        for (int t = 0; t < 450; ++t) {  // spans two autoresets of the 200-step episodes
            torch::Tensor a = torch::rand({5, serial->spec().act_dim}) * 2 - 1;
            const StepBatch& x = serial->step(a);
            const StepBatch& y = threaded->step(a);
            REQUIRE(torch::equal(x.next_obs, y.next_obs));
            REQUIRE(torch::equal(x.reward, y.reward));
            REQUIRE(torch::equal(x.truncated, y.truncated));
            REQUIRE(torch::equal(serial->obs(), threaded->obs()));
        }
    }
}

TEST_CASE("VecEnv state: the packed records and older checkpoints' per-env records load alike",
          "[vec_env][checkpoint]") {
    torch::manual_seed(3);
    const auto actions = torch::rand({8, 3, 1}) * 2 - 1;
    auto original = acerac::make_vec_env("Pendulum", {}, 3, 1);
    original->reset(11);
    for (int t = 0; t < 4; ++t) original->step(actions[t]);
    acerac::TensorArchive packed;
    original->save(packed);

    // The layout before the packed records: one byte tensor per env, "env<i>".
    acerac::TensorArchive older;
    torch::Tensor t, states, sizes;
    for (const char* key :
         {"num_envs", "obs", "episode_start", "running_return", "running_length"}) {
        packed.read(key, t);
        older.write(key, t);
    }
    packed.read("env_states", states);
    packed.read("env_state_sizes", sizes);
    REQUIRE(sizes.size(0) == 3);
    int64_t offset = 0;
    for (int i = 0; i < 3; ++i) {
        const int64_t size = sizes[i].item<int64_t>();
        older.write("env" + std::to_string(i), states.narrow(0, offset, size).clone());
        offset += size;
    }
    REQUIRE(offset == states.numel());

    auto from_packed = acerac::make_vec_env("Pendulum", {}, 3, 1);
    auto from_older = acerac::make_vec_env("Pendulum", {}, 3, 1);
    from_packed->load(acerac::TensorArchive::from_bytes(packed.to_bytes(), "packed"));
    from_older->load(older);
    for (int t = 4; t < 8; ++t) {
        const auto& want = original->step(actions[t]);
        CHECK(torch::equal(from_packed->step(actions[t]).obs, want.obs));
        CHECK(torch::equal(from_older->step(actions[t]).obs, want.obs));
    }

    // Sizes that do not tile the bytes are refused.
    acerac::TensorArchive bad = older;
    bad.write("env_states", states);
    bad.write("env_state_sizes", sizes + 1);
    CHECK_THROWS_WITH(from_packed->load(bad), Catch::Contains("do not tile env_states"));
}
