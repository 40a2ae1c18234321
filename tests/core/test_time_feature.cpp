// --time-feature (TimeFeatureEnv): the remaining time 1 - t/T as the last observation, 1 at every
// reset and 0 at a truncation, the wrapped env's own observations untouched, the state saved with
// the env's, and every env the registry builds for a run wrapped alike.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/time_feature.h"
#include "acerac/core/env/vec_env.h"
#include "toy_envs.h"

using acerac::testing::CountingEnv;

namespace {
std::unique_ptr<acerac::VecEnv> counting_with_feature(int n, int max_steps, int terminate_at) {
    std::vector<std::unique_ptr<acerac::Env>> envs;
    for (int i = 0; i < n; ++i) {
        envs.push_back(std::make_unique<acerac::TimeFeatureEnv>(
            std::make_unique<CountingEnv>(max_steps, terminate_at)));
    }
    return std::make_unique<acerac::VecEnv>(std::move(envs), 1);
}
}  // namespace

TEST_CASE("time feature: 1 - t/T from 1 at the reset to 0 at the truncation", "[time_feature]") {
    auto env = counting_with_feature(2, 4, 0);
    REQUIRE(env->spec().obs_dim == 4);
    env->reset(7);
    CHECK(env->obs()[0][3].item<float>() == 1.0f);
    CHECK(env->obs()[1][2].item<float>() == 8.0f);  // the inner env's columns come first
    for (int t = 1; t <= 4; ++t) {
        const acerac::StepBatch& b = env->step(torch::full({2, 1}, 0.25));
        CHECK(b.next_obs[0][0].item<float>() == t);  // the step counter, untouched
        CHECK(b.next_obs[0][3].item<float>() == Approx(1.0 - t / 4.0));
        CHECK(b.truncated[0].item<bool>() == (t == 4));
    }
    // The final observation of the truncated episode carries 0, the next episode starts at 1.
    CHECK(env->obs()[0][3].item<float>() == 1.0f);
    CHECK(env->episode_start().all().item<bool>());
}

TEST_CASE("time feature: a terminated episode restarts the feature too", "[time_feature]") {
    auto env = counting_with_feature(1, 10, 3);
    env->reset(0);
    for (int t = 1; t <= 3; ++t) env->step(torch::zeros({1, 1}));
    CHECK(env->obs()[0][3].item<float>() == 1.0f);
    const acerac::StepBatch& b = env->step(torch::zeros({1, 1}));
    CHECK(b.next_obs[0][3].item<float>() == Approx(0.9));
}

TEST_CASE("time feature: the registry wraps, the inner observations are the plain env's",
          "[time_feature]") {
    acerac::EnvOptions with;
    with.time_feature = true;
    auto plain = acerac::make_vec_env("Pendulum", acerac::EnvOptions{}, 2, 1);
    auto wrapped = acerac::make_vec_env("Pendulum", with, 2, 1);
    const int d = plain->spec().obs_dim;
    REQUIRE(wrapped->spec().obs_dim == d + 1);
    const int T = wrapped->spec().max_episode_steps;
    plain->reset(3);
    wrapped->reset(3);
    for (int t = 1; t <= 5; ++t) {
        const torch::Tensor a = torch::full({2, 1}, 0.1 * t);
        const torch::Tensor p = plain->step(a).next_obs.clone();
        const torch::Tensor w = wrapped->step(a).next_obs;
        CHECK(torch::equal(w.slice(1, 0, d), p));
        CHECK(w[1][d].item<float>() == static_cast<float>(1.0 - static_cast<double>(t) / T));
    }
}

TEST_CASE("time feature: the saved state continues the episode clock exactly", "[time_feature]") {
    acerac::EnvOptions with;
    with.time_feature = true;
    auto env = acerac::make_vec_env("Pendulum", with, 1, 1);
    env->reset(5);
    for (int t = 0; t < 3; ++t) env->step(torch::full({1, 1}, 0.3));
    acerac::TensorArchive saved;
    env->save(saved);
    const torch::Tensor next = env->step(torch::full({1, 1}, -0.2)).next_obs.clone();
    auto restored = acerac::make_vec_env("Pendulum", with, 1, 1);
    restored->load(saved);
    CHECK(torch::equal(restored->step(torch::full({1, 1}, -0.2)).next_obs, next));
    CHECK(next[0][3].item<float>() ==
          static_cast<float>(1.0 - 4.0 / env->spec().max_episode_steps));
}

TEST_CASE("time feature: an env without a time limit is refused with the reason",
          "[time_feature]") {
    CHECK_THROWS_WITH(acerac::TimeFeatureEnv(std::make_unique<CountingEnv>(0, 0)),
                      Catch::Contains("no time limit"));
}
