// SAC: the squashed Gaussian against a numerical change of variables, the objectives against
// hand computations, Polyak targets, checkpoints, determinism and learning Pendulum.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "acerac/core/run/smoothness.h"
#include "baselines/sac/sac.h"
#include "tests/learning/cli_training.h"
#include "tests/support/agent_harness.h"

namespace sac = acerac::sac;
using acerac::sac::SacAgent;
using acerac::sac::SacOptions;

namespace {

double normal_log_pdf(double x, double mean, double std) {
    const double z = (x - mean) / std;
    return -0.5 * z * z - std::log(std) - 0.5 * std::log(2 * M_PI);
}

// The settings the Pendulum tests use; documented where they differ from the paper's defaults.
SacOptions pendulum_options() {
    SacOptions o;
    o.off_policy().learning_starts(
        1000);  // Pendulum episodes are 200 steps: 5 random episodes of warm-up
    return o;
}

// An agent on one Pendulum env learning from step 64 (minibatches of 32), run to its first
// gradient step; alpha_move is how far that step moved log alpha.
struct FirstGradientStep {
    std::unique_ptr<SacAgent> agent;
    std::unique_ptr<acerac::VecEnv> env;
    acerac::Metrics metrics;
    double alpha_move = 0;
};

FirstGradientStep first_gradient_step(SacOptions options) {
    options.off_policy().learning_starts(64).batch_size(32);
    FirstGradientStep run{
        acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(1, 6), options),
        acerac::testing::pendulum(1, 6),
        {},
        0};
    double before = 0;
    while (run.metrics.empty()) {
        before = run.agent->log_alpha().item<double>();
        acerac::testing::loop_step(*run.agent, *run.env, &run.metrics);
    }
    REQUIRE(run.agent->gradient_steps_done() == 1);
    run.alpha_move = run.agent->log_alpha().item<double>() - before;
    return run;
}

}  // namespace

TEST_CASE("SAC squashed log-prob equals a numerical change of variables", "[sac]") {
    // Density of a = tanh(u), u ~ N(m, s): p(a) = N(atanh(a); m, s) |d atanh(a) / da|, with the
    // derivative taken by central differences in double precision (nothing shared with the
    // closed form in the code under test).
    const double m0 = 0.3, s0 = 0.7, m1 = -1.1, s1 = 0.2;
    auto mean = torch::tensor({{m0, m1}}, torch::kFloat64);
    auto log_std = torch::tensor({{std::log(s0), std::log(s1)}}, torch::kFloat64);
    for (double u0 : {-2.0, -0.4, 0.0, 0.9, 2.5}) {
        const double u1 = -0.5 * u0 - 1.0;
        auto u = torch::tensor({{u0, u1}}, torch::kFloat64);
        double expected = 0;
        for (auto [ui, mi, si] : {std::tuple{u0, m0, s0}, std::tuple{u1, m1, s1}}) {
            const double a = std::tanh(ui), h = 1e-6;
            const double du_da = (std::atanh(a + h) - std::atanh(a - h)) / (2 * h);
            expected += normal_log_pdf(std::atanh(a), mi, si) + std::log(du_da);
        }
        const double got = sac::squashed_gaussian_log_prob(mean, log_std, u).item<double>();
        CHECK(got == Approx(expected).epsilon(1e-6));
    }
}

TEST_CASE("SAC squashed density integrates to one over (-1, 1)", "[sac]") {
    const int n = 400001;
    auto a = torch::linspace(-1 + 1e-9, 1 - 1e-9, n, torch::kFloat64).unsqueeze(1);
    auto u = torch::atanh(a);
    auto mean = torch::full({n, 1}, 0.4, torch::kFloat64);
    auto log_std = torch::full({n, 1}, std::log(0.8), torch::kFloat64);
    auto p = torch::exp(sac::squashed_gaussian_log_prob(mean, log_std, u));
    const double integral = torch::trapz(p, a.squeeze(1)).item<double>();
    CHECK(integral == Approx(1.0).epsilon(1e-4));
}

TEST_CASE("SAC log-prob stays finite and exact where tanh saturates", "[sac]") {
    // float32 tanh(12) rounds to 1, so log(1 - tanh^2) would be -inf; the exact value is
    // log 4 - 2|u| - 2 log(1 + e^{-2|u|}).
    const double u = 12.0;
    auto lp = sac::squashed_gaussian_log_prob(torch::zeros({1, 1}), torch::zeros({1, 1}),
                                              torch::full({1, 1}, u));
    const double log_det = std::log(4.0) - 2 * u - 2 * std::log1p(std::exp(-2 * u));
    CHECK(std::isfinite(lp.item<double>()));
    CHECK(lp.item<double>() == Approx(normal_log_pdf(u, 0, 1) - log_det).epsilon(1e-5));
}

TEST_CASE("SAC soft Q target, actor and temperature losses match hand computations", "[sac]") {
    auto r = torch::tensor({1.0f, 2.0f});
    auto term = torch::tensor({0.0f, 1.0f});
    auto nq1 = torch::tensor({10.0f, 5.0f});
    auto nq2 = torch::tensor({8.0f, 7.0f});
    auto nlogp = torch::tensor({-1.0f, 0.5f});
    // y0 = 3*1 + 0.9 * (min(10, 8) - 0.2 * (-1)) = 3 + 0.9 * 8.2; y1 = 3*2 (terminal: no bootstrap)
    auto y = sac::soft_q_target(r, term, nq1, nq2, nlogp, 0.2, 0.9, 3.0);
    CHECK(y[0].item<double>() == Approx(10.38));
    CHECK(y[1].item<double>() == Approx(6.0));

    // mean(0.2 * -1 - min(1, 2), 0.2 * 0.5 - min(4, 3)) = mean(-1.2, -2.9)
    auto pi = sac::actor_loss(nlogp, torch::tensor({1.0f, 4.0f}), torch::tensor({2.0f, 3.0f}), 0.2);
    CHECK(pi.item<double>() == Approx(-2.05));

    // J(log a) = -log a * mean(logp + target) = -log(0.5) * mean(-3, -1.5); dJ/dlog a = 2.25 > 0:
    // the policy's entropy (0.25 nats on average) is above the target (-2), so alpha decreases.
    auto log_alpha = torch::full({1}, std::log(0.5)).set_requires_grad(true);
    auto j = sac::alpha_loss(log_alpha, nlogp, -2.0);
    CHECK(j.item<double>() == Approx(std::log(0.5) * 2.25));
    j.backward();
    CHECK(log_alpha.grad().item<double>() == Approx(2.25));
}

TEST_CASE("SAC target networks move by exactly the smoothing coefficient", "[sac]") {
    SacOptions options = pendulum_options();
    options.off_policy().learning_starts(64).batch_size(32);
    options.tau(0.005);
    auto env = acerac::testing::pendulum(1, 3);
    auto made = acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(1, 3), options);
    SacAgent& agent = *made;
    // Targets start as copies of the online critics.
    for (size_t i = 0; i < agent.q1()->parameters().size(); ++i) {
        REQUIRE(torch::equal(agent.q1()->parameters()[i], agent.q1_target()->parameters()[i]));
    }
    while (!agent.ready_to_update()) {
        torch::Tensor a = agent.act(env->obs(), env->episode_start(), acerac::ActMode::kExplore);
        agent.observe(env->step(a));
    }
    for (int k = 0; k < 3; ++k) {
        std::vector<torch::Tensor> before;
        for (auto& p : agent.q1_target()->parameters()) before.push_back(p.clone());
        agent.update();
        auto online = agent.q1()->parameters();
        auto target = agent.q1_target()->parameters();
        double moved = 0;
        for (size_t i = 0; i < target.size(); ++i) {
            auto expected = before[i] + 0.005 * (online[i] - before[i]);
            REQUIRE(torch::allclose(target[i], expected, 1e-6, 1e-9));
            moved += (target[i] - before[i]).abs().sum().item<double>();
        }
        REQUIRE(moved > 0);  // the online critic did move, so the check has something to see
    }
}

TEST_CASE("SAC options reject bad values naming the flag", "[sac]") {
    using Catch::Contains;
    CHECK_THROWS_WITH(SacOptions().tau(0).validate(), Contains("--tau") && Contains("0"));
    CHECK_THROWS_WITH(SacOptions().lr(-1).validate(), Contains("--lr"));
    CHECK_THROWS_WITH(SacOptions().off_policy(acerac::OffPolicyOptions().batch_size(0)).validate(),
                      Contains("--batch-size"));
    CHECK_THROWS_WITH(SacOptions().network(acerac::NetworkOptions().activation("gelu")).validate(),
                      Contains("--activation") && Contains("gelu"));
    CHECK_THROWS_WITH(SacOptions().gamma(1.5).validate(), Contains("--gamma"));
    CHECK_THROWS_WITH(SacOptions().update_order("parallel").validate(),
                      Contains("--update-order") && Contains("parallel"));
    CHECK_NOTHROW(SacOptions().validate());
    CHECK_NOTHROW(SacOptions().update_order("simultaneous").validate());
}

TEST_CASE("SAC save/load round trip gives identical actions and updates", "[sac][checkpoint]") {
    SacOptions options = pendulum_options();
    options.off_policy().learning_starts(100).batch_size(32);
    acerac::testing::check_round_trip<SacAgent>(options, 150, 60);
}

TEST_CASE("SAC with one seed gives identical first 1000 steps", "[sac][determinism]") {
    SacOptions options = pendulum_options();
    options.off_policy().learning_starts(400).batch_size(32);
    acerac::testing::check_determinism<SacAgent>(options, 1000);
}

TEST_CASE("SAC simultaneous update on two threads gives exactly the one-thread result",
          "[sac][threads]") {
    // The actor half (its loss through the critics' starting weights, backward, Adam, then the
    // temperature) beside the critic half (Q regression, backward, then Adam once the actor's
    // backward is done); nothing they compute may depend on running at once.
    SacOptions o = pendulum_options();
    o.update_order("simultaneous").off_policy().buffer_size(600).batch_size(64).learning_starts(50);
    const auto initial = acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(2, 5), o);
    auto [serial, threaded] = acerac::testing::check_threads_identical<SacAgent>(o);
    CHECK(acerac::testing::same_parameters(*serial->actor(), *threaded->actor()));
    CHECK(acerac::testing::same_parameters(*serial->q1(), *threaded->q1()));
    CHECK(acerac::testing::same_parameters(*serial->q1_target(), *threaded->q1_target()));
    CHECK(serial->alpha() == threaded->alpha());
    CHECK_FALSE(acerac::testing::same_parameters(*serial->actor(), *initial->actor()));
}

TEST_CASE("SAC update orders: the same critic step, a different actor step", "[sac][threads]") {
    // Same seed, same minibatches and draws: the critics' first update is the same in both
    // orders; the actor's differs, as its loss reads the critics before vs after that step.
    SacOptions sequential = pendulum_options();
    sequential.off_policy().buffer_size(600).batch_size(64).learning_starts(50);
    SacOptions simultaneous = sequential;
    simultaneous.update_order("simultaneous");
    auto context = acerac::testing::pendulum_context(1, 4);
    auto a = acerac::make_agent<SacAgent>(context, sequential);
    auto b = acerac::make_agent<SacAgent>(context, simultaneous);
    auto env = acerac::testing::pendulum(1, 9);
    while (!a->ready_to_update()) {
        torch::Tensor obs = env->obs().clone(), start = env->episode_start().clone();
        torch::Tensor action = a->act(obs, start, acerac::ActMode::kExplore).clone();
        REQUIRE(torch::equal(action, b->act(obs, start, acerac::ActMode::kExplore)));
        const auto& batch = env->step(action);
        a->observe(batch);
        b->observe(batch);
    }
    const auto ma = a->update(), mb = b->update();
    auto value = [](const acerac::Metrics& m, const std::string& name) {
        for (const auto& [key, v] : m.values)
            if (key == name) return v;
        FAIL("no metric " << name);
        return 0.0;
    };
    CHECK(value(ma, "loss/critic") == value(mb, "loss/critic"));
    CHECK(acerac::testing::same_parameters(*a->q1(), *b->q1()));
    CHECK(value(ma, "loss/actor") != value(mb, "loss/actor"));
    CHECK_FALSE(acerac::testing::same_parameters(*a->actor(), *b->actor()));
}

// Single evaluations swing: seeds 0-2 scored -131, -119, -119 at 6000 steps and -333, -514, -109
// at 8000 (10 deterministic episodes each), so the threshold is the other agents' -400, not the
// -250 one lucky seed met.
TEST_CASE("SAC learns Pendulum (acerac train, median of 3 seeds)", "[sac][learning]") {
    acerac::testing::check_learns_pendulum("sac", 8000, 2000, -400);
}

TEST_CASE("SAC critic target on a hand-built replay: terminated stops, truncated bootstraps",
          "[sac][truncation]") {
    SacOptions options = pendulum_options();
    options.reward_scale(2.0).gamma(0.9);
    options.off_policy().learning_starts(2).batch_size(2);
    auto agent = acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(1, 4), options);
    const auto rows = acerac::testing::feed_terminated_then_truncated(*agent, 3);
    const torch::Tensor &reward = rows.reward, &next_obs = rows.next_obs;
    torch::Generator g1 = at::detail::createCPUGenerator(5), g2 = at::detail::createCPUGenerator(5);
    const torch::Tensor y = agent->critic_target(reward, next_obs, rows.terminated, g1);
    // Independently: next action from the same noise, soft value from the target critics.
    torch::NoGradGuard no_grad;
    auto [mean, log_std] = agent->actor()->forward(next_obs);
    const torch::Tensor noise = torch::randn(mean.sizes(), g2, torch::kFloat32);
    const torch::Tensor u = mean + torch::exp(log_std) * noise;
    const torch::Tensor a = torch::tanh(u);
    const double log_prob = sac::squashed_gaussian_log_prob(mean, log_std, u)[1].item<double>();
    const double q1 = agent->q1_target()->forward(next_obs, a)[1].item<double>();
    const double q2 = agent->q2_target()->forward(next_obs, a)[1].item<double>();
    CHECK(y[0].item<double>() == Approx(2.0 * 1.5));  // terminated: r only
    const double bootstrapped = 2.0 * -0.5 + 0.9 * (std::min(q1, q2) - agent->alpha() * log_prob);
    CHECK(y[1].item<double>() == Approx(bootstrapped).epsilon(1e-5));  // truncated: bootstraps
    CHECK(std::abs(bootstrapped - 2.0 * -0.5) > 1e-3);                 // the two cases differ here
}

TEST_CASE("SAC temperature moves toward the target entropy", "[sac][alpha]") {
    // Target far above the policy's entropy: alpha must grow; far below: alpha must shrink.
    for (double per_dim : {5.0, -5.0}) {
        INFO("target entropy per dim " << per_dim);
        SacOptions options = pendulum_options();
        options.target_entropy_per_dim(per_dim).lr(1e-2);
        options.off_policy().learning_starts(32).batch_size(32);
        auto env = acerac::testing::pendulum(1, 6);
        auto agent = acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(1, 6), options);
        const double before = agent->alpha();
        for (int t = 0; t < 80; ++t) acerac::testing::loop_step(*agent, *env);
        if (per_dim > 0) {
            CHECK(agent->alpha() > before * 1.2);
        } else {
            CHECK(agent->alpha() < before / 1.2);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// SAC as RLlib ran it (docs/baselines.md#sac-as-rllib-ran-it)
// ---------------------------------------------------------------------------------------------

TEST_CASE("SAC alpha_lr is the temperature's step-size: the first move is Adam's first step",
          "[sac][alpha]") {
    // Adam's first step from zero moments is lr * g / (|g| + 1e-8) (bias-corrected m = g,
    // v = g^2), i.e. lr in size whatever the gradient g of the temperature loss, unless |g| is
    // tiny; so log alpha moves by exactly the temperature's step-size at the first gradient step.
    auto first_move = [](double lr, double alpha_lr) {
        SacOptions options = pendulum_options();
        options.lr(lr).alpha_lr(alpha_lr);
        return first_gradient_step(options).alpha_move;
    };
    CHECK(std::abs(first_move(3e-4, 0.05)) == Approx(0.05).epsilon(1e-4));
    CHECK(std::abs(first_move(3e-4, 1e-3)) == Approx(1e-3).epsilon(1e-4));
    CHECK(std::abs(first_move(3e-4, 0.0)) == Approx(3e-4).epsilon(1e-4));  // 0: the same as lr
    CHECK(std::abs(first_move(2e-3, 0.0)) == Approx(2e-3).epsilon(1e-4));
    CHECK_THROWS_WITH(SacOptions().alpha_lr(-1).validate(), Catch::Contains("--alpha-lr"));
}

TEST_CASE("SAC lr_decay_steps: every step-size decays linearly to 0 over the env steps, then stops",
          "[sac][schedule]") {
    // One env, learning from step 64, decay over 128 env steps: the first gradient step (64 env
    // steps observed) runs at half the step-sizes, so log alpha's first Adam move (see the
    // alpha_lr case) is half the temperature's step-size; from 128 steps on every step-size is 0
    // and Adam leaves the actor unchanged.
    SacOptions options = pendulum_options();
    options.lr(3e-3).alpha_lr(0.04).lr_decay_steps(128);
    auto [agent, env, m, alpha_move] = first_gradient_step(options);
    REQUIRE(agent->env_steps() == 64);
    CHECK(std::abs(alpha_move) == Approx(0.02).epsilon(1e-4));
    CHECK(m.get("train/lr") == Approx(1.5e-3).epsilon(1e-12));
    while (agent->env_steps() < 100) acerac::testing::loop_step(*agent, *env, &m);
    CHECK(m.get("train/lr") == Approx(3e-3 * (1 - 100.0 / 128)).epsilon(1e-12));
    while (agent->env_steps() < 128) acerac::testing::loop_step(*agent, *env, &m);
    std::vector<torch::Tensor> frozen;
    for (const auto& p : agent->actor()->parameters()) frozen.push_back(p.detach().clone());
    const double alpha_frozen = agent->log_alpha().item<double>();
    for (int t = 0; t < 20; ++t) acerac::testing::loop_step(*agent, *env, &m);
    CHECK(m.get("train/lr") == 0.0);
    const auto now = agent->actor()->parameters();
    for (size_t i = 0; i < frozen.size(); ++i) CHECK(torch::equal(frozen[i], now[i]));
    CHECK(agent->log_alpha().item<double>() == alpha_frozen);
    CHECK_THROWS_WITH(SacOptions().lr_decay_steps(-1).validate(),
                      Catch::Contains("--lr-decay-steps"));
}

TEST_CASE("SAC bootstrap_at_termination: a terminated step bootstraps like any other",
          "[sac][truncation]") {
    SacOptions options = pendulum_options();
    options.reward_scale(2.0).gamma(0.9).bootstrap_at_termination(true);
    options.off_policy().learning_starts(2).batch_size(2);
    auto agent = acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(1, 4), options);
    acerac::testing::feed(*agent, {{1.5f, true, false, true}, {-0.5f, false, true, false}}, 3);
    const auto& replay = agent->replay();
    REQUIRE(replay.field("terminated")[0][0].item<bool>());  // stored as terminated
    const torch::Tensor reward = replay.field("reward").narrow(0, 0, 2).squeeze(1);
    const torch::Tensor next_obs = replay.field("next_obs").narrow(0, 0, 2).squeeze(1);
    const torch::Tensor terminated = replay.field("terminated").narrow(0, 0, 2).squeeze(1);
    torch::Generator g1 = at::detail::createCPUGenerator(5), g2 = at::detail::createCPUGenerator(5);
    const torch::Tensor y =
        agent->critic_target(reward, next_obs, terminated.to(torch::kFloat32), g1);
    torch::NoGradGuard no_grad;
    auto [mean, log_std] = agent->actor()->forward(next_obs);
    const torch::Tensor u = mean + torch::exp(log_std) * torch::randn(mean.sizes(), g2);
    const torch::Tensor a = torch::tanh(u);
    const torch::Tensor log_prob = sac::squashed_gaussian_log_prob(mean, log_std, u);
    for (int i = 0; i < 2; ++i) {
        const double q = std::min(agent->q1_target()->forward(next_obs, a)[i].item<double>(),
                                  agent->q2_target()->forward(next_obs, a)[i].item<double>());
        const double r = reward[i].item<double>();
        const double expected = 2.0 * r + 0.9 * (q - agent->alpha() * log_prob[i].item<double>());
        CHECK(y[i].item<double>() == Approx(expected).epsilon(1e-5));
        CHECK(std::abs(expected - 2.0 * r) > 1e-3);
    }
}

TEST_CASE("SAC --config-set rllib is valid for the four Bullet envs", "[sac][cli]") {
    const std::filesystem::path dir =
        std::filesystem::path(__FILE__).parent_path().parent_path() / "configs" / "rllib";
    for (const char* env : {"Hopper", "Walker2D", "HalfCheetah", "Ant"}) {
        INFO(env);
        const auto file = dir / (std::string(env) + ".ini");
        REQUIRE(std::filesystem::exists(file));
        const std::string cmd = std::string(ACERAC_CLI) + " train --algo sac --env " + env +
                                " --config-set rllib --dry-run > /dev/null 2>&1";
        CHECK(std::system(cmd.c_str()) == 0);
    }
}

TEST_CASE("SAC normalisation: statistics two-pass exact - frozen in evaluation - checkpointed",
          "[sac][normalization]") {
    SacOptions options = pendulum_options();
    options.off_policy().learning_starts(400).batch_size(32).buffer_size(1000);
    options.off_policy().normalization().normalize_obs(true).normalize_reward(true);
    acerac::testing::check_normalization<SacAgent>(options, options.gamma(), 250);
}

namespace {

SacOptions gsde_options(int64_t sample_freq) {
    SacOptions o = pendulum_options();
    o.noise().noise("gsde").sde_sample_freq(sample_freq);
    o.network().hidden({32, 32});
    return o;
}

}  // namespace

TEST_CASE("SAC gSDE: the soft target's next actions and log-densities are gSDE's", "[sac][gsde]") {
    SacOptions options = gsde_options(-1);
    options.gamma(0.9);
    options.off_policy().learning_starts(2).batch_size(2);
    auto agent = acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(1, 4), options);
    {
        torch::NoGradGuard no_grad;  // distinct σ_ij, so that a wrong index shows
        agent->gsde()->log_std().copy_(torch::linspace(-2.0, 0.0, 32).reshape({32, 1}));
    }
    const auto rows = acerac::testing::feed_terminated_then_truncated(*agent, 3);
    torch::Generator g1 = at::detail::createCPUGenerator(5), g2 = at::detail::createCPUGenerator(5);
    const torch::Tensor y = agent->critic_target(rows.reward, rows.next_obs, rows.terminated, g1);
    // Independently: θ from the same stream, u = μ + θᵀz, its Gaussian per state by explicit
    // sums, the tanh correction as log(1 - tanh²) directly.
    torch::NoGradGuard no_grad;
    const acerac::MlpOutput out = agent->actor()->forward_sde(rows.next_obs);
    const torch::Tensor sigma = agent->gsde()->log_std().exp();
    const torch::Tensor theta = sigma * torch::randn({1, 32, 1}, g2, torch::kFloat32)[0];
    const torch::Tensor z = out.features[1];
    double u = out.output[1][0].item<double>(), var = 1e-6;
    for (int i = 0; i < 32; ++i) {
        u += z[i].item<double>() * theta[i][0].item<double>();
        var += std::pow(z[i].item<double>() * sigma[i][0].item<double>(), 2);
    }
    const double log_prob = normal_log_pdf(u, out.output[1][0].item<double>(), std::sqrt(var)) -
                            std::log(1.0 - std::pow(std::tanh(u), 2));
    const torch::Tensor a = torch::tensor({{static_cast<float>(std::tanh(u))}});
    const torch::Tensor s1 = rows.next_obs[1].unsqueeze(0);
    const double q1 = agent->q1_target()->forward(s1, a)[0].item<double>();
    const double q2 = agent->q2_target()->forward(s1, a)[0].item<double>();
    const double expected =
        rows.reward[1].item<double>() + 0.9 * (std::min(q1, q2) - agent->alpha() * log_prob);
    CHECK(y[1].item<double>() == Approx(expected).epsilon(1e-4));
}

TEST_CASE("SAC gSDE acting: theta^T z(s) kept for --sde-sample-freq steps, then redrawn",
          "[sac][gsde]") {
    SacOptions options = gsde_options(4);
    options.uniform_warmup(false);
    auto agent = acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(2, 3), options);
    auto env = acerac::testing::pendulum(2, 3);
    torch::Tensor previous;
    for (int t = 0; t < 12; ++t) {
        const torch::Tensor obs = env->obs().clone(), start = env->episode_start().clone();
        const torch::Tensor a = agent->act(obs, start, acerac::ActMode::kExplore).clone();
        const torch::Tensor matrices = agent->gsde_acting()->matrices().clone();
        INFO("step " << t);
        // The exploration is the matrices' map of this state's features.
        torch::NoGradGuard no_grad;
        const acerac::MlpOutput out = agent->actor()->forward_sde(obs);
        const torch::Tensor eps = torch::bmm(out.features.unsqueeze(1), matrices).squeeze(1);
        CHECK(torch::allclose(a, torch::tanh(out.output + eps), 1e-5, 1e-6));
        if (t > 0) CHECK(torch::equal(matrices, previous) == (t % 4 != 0));
        CHECK_FALSE(torch::equal(matrices[0], matrices[1]));  // one matrix per env
        previous = matrices;
        agent->observe(env->step(a));
    }
}

TEST_CASE("SAC gSDE exploration is smoother than white noise of the same scale",
          "[sac][gsde][smoothness]") {
    // One Pendulum env, 200 steps (an episode), matrices kept 8 steps: the exploration
    // eps_t = atanh(a_t) - mu(s_t) against white noise of eps's own sd. White noise puts about
    // (f_N - cutoff) / f_N = half its power above the 5 Hz cutoff (Nyquist 10 Hz); gSDE's noise
    // follows the state between draws, so far less.
    SacOptions options = gsde_options(8);
    options.uniform_warmup(false);
    auto agent = acerac::make_agent<SacAgent>(acerac::testing::pendulum_context(1, 5), options);
    auto env = acerac::testing::pendulum(1, 5);
    std::vector<float> eps;
    for (int t = 0; t < 200; ++t) {
        const torch::Tensor obs = env->obs().clone();
        const torch::Tensor a =
            agent->act(obs, env->episode_start(), acerac::ActMode::kExplore).clone();
        {
            torch::NoGradGuard no_grad;
            const torch::Tensor mean = agent->actor()->forward_sde(obs).output;
            eps.push_back((torch::atanh(a.clamp(-1.0 + 1e-6, 1.0 - 1e-6)) - mean).item<float>());
        }
        agent->observe(env->step(a));
    }
    const torch::Tensor e = torch::tensor(eps);
    REQUIRE(e.std().item<double>() > 1e-3);  // it explores at all
    torch::Generator gen = at::detail::createCPUGenerator(9);
    const torch::Tensor white = torch::randn({200}, gen) * e.std();
    const std::vector<float> white_eps(white.data_ptr<float>(), white.data_ptr<float>() + 200);
    const double dt = env->spec().control_dt;
    const auto g = acerac::action_smoothness(eps, 1, dt, acerac::kDefaultSmoothnessCutoffHz);
    const auto w = acerac::action_smoothness(white_eps, 1, dt, acerac::kDefaultSmoothnessCutoffHz);
    INFO("gSDE hf power share " << g.hf_power_share << ", white " << w.hf_power_share);
    CHECK(w.hf_power_share > 0.3);
    CHECK(g.hf_power_share < 0.5 * w.hf_power_share);
    CHECK(g.msd < 0.5 * w.msd);
}

TEST_CASE("SAC gSDE save/load round trip gives identical actions and updates",
          "[sac][gsde][checkpoint]") {
    SacOptions options = gsde_options(5);
    options.off_policy().learning_starts(100).batch_size(32);
    acerac::testing::check_round_trip<SacAgent>(options, 150, 60);
}

TEST_CASE("SAC with gSDE learns Pendulum (acerac train, median of 3 seeds)",
          "[sac][gsde][learning]") {
    acerac::testing::check_learns_pendulum("sac", 8000, 2000, -400,
                                           "--noise gsde --sde-sample-freq 8");
}
