// The random agent: uniform exploration in the action box, and an evaluation action that leaves
// the exploration stream alone (the Agent contract in acerac/core/agent/agent.h).
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "baselines/random/random_agent.h"
#include "tests/support/agent_harness.h"

using acerac::ActMode;
using acerac::random::RandomAgent;
using acerac::random::RandomOptions;

namespace {

torch::Tensor explore(RandomAgent& agent, const torch::Tensor& obs) {
    return agent.act(obs, torch::ones({obs.size(0)}, torch::kBool), ActMode::kExplore);
}

torch::Tensor evaluate(RandomAgent& agent, const torch::Tensor& obs) {
    return agent.act(obs, torch::ones({obs.size(0)}, torch::kBool), ActMode::kDeterministic);
}

}  // namespace

TEST_CASE("random agent: evaluation does not move the exploration stream", "[random]") {
    RandomAgent plain(acerac::testing::pendulum_context(2, 7), RandomOptions{});
    RandomAgent evaluated(acerac::testing::pendulum_context(2, 7), RandomOptions{});
    const torch::Tensor obs = torch::randn({2, 3});
    const torch::Tensor first = explore(plain, obs);
    REQUIRE(torch::equal(first, explore(evaluated, obs)));
    evaluate(evaluated, torch::randn({5, 3}));
    REQUIRE(torch::equal(explore(plain, obs), explore(evaluated, obs)));
}

TEST_CASE("random agent: the evaluation action is a function of the observation", "[random]") {
    RandomAgent agent(acerac::testing::pendulum_context(1, 3), RandomOptions{});
    // Fixed observations: drawn from the unseeded global generator they differed from run to run
    // under ASan (addresses), and the mean check below then failed about one run in four.
    const torch::Tensor obs =
        torch::sin(torch::arange(192, torch::kFloat32).reshape({64, 3}) * 0.731f) * 3.0f;
    const torch::Tensor a = evaluate(agent, obs);
    REQUIRE(torch::equal(a, evaluate(agent, obs)));
    // Row i depends on row i only: the same observation in another batch gets the same action.
    REQUIRE(torch::equal(a.slice(0, 10, 11), evaluate(agent, obs.slice(0, 10, 11))));
    // Different observations get different actions, spread over the box like the exploration's.
    REQUIRE_FALSE(torch::equal(a[0], a[1]));
    REQUIRE(a.min().item<float>() >= -1.0f);
    REQUIRE(a.max().item<float>() <= 1.0f);
    REQUIRE(a.mean().item<double>() == Approx(0.0).margin(0.15));  // 64 draws: sd 0.07
    // Another seed gives another function.
    RandomAgent other(acerac::testing::pendulum_context(1, 4), RandomOptions{});
    REQUIRE_FALSE(torch::equal(a, evaluate(other, obs)));
}
