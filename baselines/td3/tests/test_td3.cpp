// TD3: the smoothing noise against the clipped normal's closed form, the critic target on a
// hand-built replay against a computation of its own, the delayed actor and target updates,
// exploration, checkpoints, determinism, and learning Pendulum (and Hopper, [.slow]).
#include <torch/torch.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "baselines/td3/td3.h"
#include "tests/learning/cli_training.h"
#include "tests/support/agent_harness.h"

namespace td3 = acerac::td3;
using acerac::td3::Td3Agent;
using acerac::td3::Td3Options;

namespace {

// The settings of configs/Pendulum.ini: 200-step episodes, so 5 episodes of uniform warm-up
// instead of the zoo's 10^4 steps.
Td3Options pendulum_options() {
    Td3Options o;
    o.off_policy().learning_starts(1000);
    return o;
}

double upper_tail(double k) { return 0.5 * std::erfc(k / std::sqrt(2.0)); }  // 1 - Phi(k)

template <typename Net>  // an Mlp or a QNetwork
std::vector<torch::Tensor> snapshot(Net& net) {
    std::vector<torch::Tensor> out;
    for (auto& p : net->parameters()) out.push_back(p.detach().clone());
    return out;
}

template <typename Net>
bool same(const std::vector<torch::Tensor>& a, Net& net) {
    auto now = net->parameters();
    for (size_t i = 0; i < a.size(); ++i)
        if (!torch::equal(a[i], now[i])) return false;
    return true;
}

}  // namespace

TEST_CASE("TD3 smoothing noise is a clipped normal: bound, clipped mass and variance",
          "[td3][smoothing]") {
    // X ~ N(0, s^2) clipped to [-c, c], k = c / s: P(|X| = c) = 2 (1 - Phi(k)) and
    // E[X^2] = s^2 (2 Phi(k) - 1 - 2 k phi(k)) + 2 c^2 (1 - Phi(k)).
    torch::Generator gen = at::detail::createCPUGenerator(3);
    for (auto [s, c] : {std::pair{1.0, 0.5}, std::pair{0.2, 0.5}, std::pair{0.5, 0.3}}) {
        INFO("std " << s << " clip " << c);
        const torch::Tensor x =
            td3::target_policy_noise({200000, 2}, s, c, gen).to(torch::kFloat64);
        const double k = c / s, n = static_cast<double>(x.numel());
        const double p_clip = 2 * upper_tail(k);
        const double phi = std::exp(-0.5 * k * k) / std::sqrt(2 * M_PI);
        const double second_moment = s * s * (1 - 2 * upper_tail(k) - 2 * k * phi) + c * c * p_clip;
        CHECK(x.abs().max().item<double>() <= c + 1e-7);
        const double clipped = (x.abs() >= c - 1e-6).to(torch::kFloat64).mean().item<double>();
        CHECK(clipped == Approx(p_clip).margin(4 * std::sqrt(p_clip * (1 - p_clip) / n) + 1e-4));
        CHECK(x.mean().item<double>() == Approx(0).margin(4 * std::sqrt(second_moment / n)));
        CHECK(x.pow(2).mean().item<double>() == Approx(second_moment).epsilon(0.01));
        CHECK(second_moment < s * s);  // the clip matters for these settings
    }
}

TEST_CASE("TD3 clipped double Q target matches a hand computation", "[td3]") {
    // y0 = 1 + 0.9 * min(10, 8) = 8.2; y1 = 2: terminated, no bootstrap.
    auto y = td3::clipped_double_q_target(torch::tensor({1.0f, 2.0f}), torch::tensor({0.0f, 1.0f}),
                                          torch::tensor({10.0f, 5.0f}), torch::tensor({8.0f, 7.0f}),
                                          0.9);
    CHECK(y[0].item<double>() == Approx(8.2));
    CHECK(y[1].item<double>() == Approx(2.0));
}

TEST_CASE("TD3 critic target on a hand-built replay: terminated stops, truncated bootstraps",
          "[td3][truncation]") {
    Td3Options options = pendulum_options();
    options.gamma(0.9).target_noise_std(1.0).target_noise_clip(0.3);  // so the clip acts
    options.off_policy().learning_starts(2).batch_size(2);
    auto agent = acerac::make_agent<Td3Agent>(acerac::testing::pendulum_context(1, 4), options);
    const auto rows = acerac::testing::feed_terminated_then_truncated(*agent, 3);
    const torch::Tensor &reward = rows.reward, &next_obs = rows.next_obs;
    torch::Generator g1 = at::detail::createCPUGenerator(5), g2 = at::detail::createCPUGenerator(5);
    const torch::Tensor y = agent->critic_target(reward, next_obs, rows.terminated, g1);

    // Independently, element by element: a~ = clip(pi'(s') + clip(eps, -c, c), -1, 1).
    torch::NoGradGuard no_grad;
    const torch::Tensor eps = torch::randn({2, 1}, g2, torch::kFloat32);
    const torch::Tensor pre = agent->actor_target()->forward(next_obs);
    torch::Tensor a = torch::empty({2, 1});
    bool clipped = false;
    for (int i = 0; i < 2; ++i) {
        const double e = eps[i][0].item<double>();
        clipped = clipped || std::abs(e) > 0.3;
        const double noisy = std::tanh(pre[i][0].item<double>()) + std::clamp(e, -0.3, 0.3);
        a[i][0] = std::clamp(noisy, -1.0, 1.0);
    }
    REQUIRE(clipped);  // the noise clip is exercised
    const double q1 = agent->q1_target()->forward(next_obs, a)[1].item<double>();
    const double q2 = agent->q2_target()->forward(next_obs, a)[1].item<double>();
    CHECK(y[0].item<double>() == Approx(1.5));  // terminated: r only
    const double bootstrapped = -0.5 + 0.9 * std::min(q1, q2);
    CHECK(y[1].item<double>() == Approx(bootstrapped).epsilon(1e-5));  // truncated: bootstraps
    CHECK(std::abs(bootstrapped + 0.5) > 1e-3);                        // the two cases differ
    CHECK(q1 != Approx(q2).epsilon(1e-4));                             // the min has a choice
}

TEST_CASE("TD3 moves the actor and the targets only every policy_delay gradient steps",
          "[td3][delay]") {
    Td3Options options = pendulum_options();
    options.policy_delay(3).tau(0.05);
    options.off_policy().learning_starts(64).batch_size(32);
    auto env = acerac::testing::pendulum(1, 3);
    auto agent = acerac::make_agent<Td3Agent>(acerac::testing::pendulum_context(1, 3), options);
    // The targets start as copies.
    CHECK(same(snapshot(agent->actor()), agent->actor_target()));
    CHECK(same(snapshot(agent->q1()), agent->q1_target()));
    while (!agent->ready_to_update()) {
        torch::Tensor a = agent->act(env->obs(), env->episode_start(), acerac::ActMode::kExplore);
        agent->observe(env->step(a));
    }
    int policy_steps = 0;
    for (int step = 1; step <= 9; ++step) {
        INFO("gradient step " << step);
        const auto actor = snapshot(agent->actor()), q1 = snapshot(agent->q1());
        const auto actor_target = snapshot(agent->actor_target());
        const auto q1_target = snapshot(agent->q1_target());
        const auto q2_target = snapshot(agent->q2_target());
        agent->update();
        CHECK_FALSE(same(q1, agent->q1()));  // the critics learn every step
        if (step % 3 != 0) {
            CHECK(same(actor, agent->actor()));
            CHECK(same(actor_target, agent->actor_target()));
            CHECK(same(q1_target, agent->q1_target()));
            CHECK(same(q2_target, agent->q2_target()));
            continue;
        }
        ++policy_steps;
        CHECK_FALSE(same(actor, agent->actor()));
        // Polyak: target = before + tau (online - before), with the online nets after this step.
        auto check_polyak = [](const auto& before, auto& target, auto& online) {
            auto t = target->parameters();
            auto o = online->parameters();
            for (size_t i = 0; i < t.size(); ++i) {
                const auto expected = before[i] + 0.05 * (o[i] - before[i]);
                REQUIRE(torch::allclose(t[i], expected, 1e-6, 1e-8));
            }
            CHECK_FALSE(same(before, target));
        };
        check_polyak(actor_target, agent->actor_target(), agent->actor());
        check_polyak(q1_target, agent->q1_target(), agent->q1());
    }
    CHECK(policy_steps == 3);
}

TEST_CASE("TD3 explores with clipped Gaussian noise around the deterministic action",
          "[td3][explore]") {
    Td3Options options = pendulum_options();
    options.noise().noise_std(0.6);
    options.off_policy().learning_starts(0);  // past warm-up: the policy plus noise
    // One env per row: the noise process keeps a state per env.
    auto agent = acerac::make_agent<Td3Agent>(acerac::testing::pendulum_context(50000, 8), options);
    const torch::Tensor obs = torch::tensor({{0.3f, -0.2f, 0.5f}}).expand({50000, 3}).contiguous();
    const torch::Tensor start = torch::zeros({50000}, torch::kBool);
    const torch::Tensor mean = agent->act(obs, start, acerac::ActMode::kDeterministic);
    {
        torch::NoGradGuard no_grad;
        CHECK(torch::allclose(mean, torch::tanh(agent->actor()->forward(obs))));
    }
    const torch::Tensor a = agent->act(obs, start, acerac::ActMode::kExplore).to(torch::kFloat64);
    const double m = mean[0][0].item<double>(), s = 0.6;
    // clip(m + N(0, s^2), -1, 1): the mass at each bound is a normal tail.
    const double at_top = (a >= 1.0).to(torch::kFloat64).mean().item<double>();
    const double at_bottom = (a <= -1.0).to(torch::kFloat64).mean().item<double>();
    CHECK(a.abs().max().item<double>() <= 1.0);
    CHECK(at_top == Approx(upper_tail((1 - m) / s)).margin(0.004));
    CHECK(at_bottom == Approx(upper_tail((1 + m) / s)).margin(0.004));
    CHECK(upper_tail((1 - m) / s) > 0.02);  // both bounds are reached often
    CHECK(upper_tail((1 + m) / s) > 0.02);
    // The clip keeps the median: m (standard error 1.25 s / sqrt(n) = 0.0034).
    CHECK(a.median().item<double>() == Approx(m).margin(0.015));

    // Deterministic acting leaves the exploration stream alone.
    auto b = acerac::make_agent<Td3Agent>(acerac::testing::pendulum_context(4, 8), options);
    auto c = acerac::make_agent<Td3Agent>(acerac::testing::pendulum_context(4, 8), options);
    b->act(obs, start, acerac::ActMode::kDeterministic);
    CHECK(torch::equal(
        b->act(obs.narrow(0, 0, 4), start.narrow(0, 0, 4), acerac::ActMode::kExplore),
        c->act(obs.narrow(0, 0, 4), start.narrow(0, 0, 4), acerac::ActMode::kExplore)));
}

TEST_CASE("TD3 options reject bad values naming the flag", "[td3]") {
    using Catch::Contains;
    CHECK_THROWS_WITH(Td3Options().policy_delay(0).validate(),
                      Contains("--policy-delay") && Contains("0"));
    CHECK_THROWS_WITH(Td3Options().tau(1.5).validate(), Contains("--tau"));
    CHECK_THROWS_WITH(Td3Options().target_noise_clip(-1).validate(),
                      Contains("--target-noise-clip"));
    CHECK_THROWS_WITH(Td3Options().noise(acerac::NoiseOptions().noise_std(-0.1)).validate(),
                      Contains("--noise-std"));
    CHECK_THROWS_WITH(Td3Options().gamma(1.5).validate(), Contains("--gamma"));
    CHECK_THROWS_WITH(Td3Options().network(acerac::NetworkOptions().hidden({})).validate(),
                      Contains("--hidden"));
    CHECK_THROWS_WITH(Td3Options().network(acerac::NetworkOptions().activation("gelu")).validate(),
                      Contains("--activation") && Contains("gelu"));
    CHECK_THROWS_WITH(Td3Options().off_policy(acerac::OffPolicyOptions().batch_size(0)).validate(),
                      Contains("--batch-size"));
    CHECK_NOTHROW(Td3Options().validate());
}

TEST_CASE("TD3 save/load mid-training gives identical actions and updates", "[td3][checkpoint]") {
    // 51 gradient steps before the copy: the next one is a delayed policy step.
    Td3Options options = pendulum_options();
    options.off_policy().learning_starts(100).batch_size(32);
    acerac::testing::check_round_trip<Td3Agent>(options, 151, 60);
}

TEST_CASE("TD3 with one seed gives identical first 1000 steps", "[td3][determinism]") {
    Td3Options options = pendulum_options();
    options.off_policy().learning_starts(400).batch_size(32);
    acerac::testing::check_determinism<Td3Agent>(options, 1000);
}

TEST_CASE("TD3 learns Pendulum (acerac train, median of 3 seeds)", "[td3][learning]") {
    acerac::testing::check_learns_pendulum("td3", 8000, 2000, -250);
}

TEST_CASE("TD3 normalisation: statistics two-pass exact - frozen in evaluation - checkpointed",
          "[td3][normalization]") {
    Td3Options options = pendulum_options();
    options.off_policy().learning_starts(400).batch_size(32).buffer_size(1000);
    options.off_policy().normalization().normalize_obs(true).normalize_reward(true);
    acerac::testing::check_normalization<Td3Agent>(options, options.gamma(), 250);
}
