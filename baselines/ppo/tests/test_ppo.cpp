// PPO: GAE against hand computations and analytic limits, the clipped losses, the KL early stop,
// checkpoints, determinism and learning Pendulum.
#include <sys/wait.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "baselines/ppo/ppo.h"
#include "tests/learning/cli_training.h"
#include "tests/support/agent_harness.h"

namespace ppo = acerac::ppo;
using acerac::ppo::PpoAgent;
using acerac::ppo::PpoOptions;

TEST_CASE("PPO GAE matches a hand-computed trajectory", "[ppo][gae]") {
    // Three envs, three steps, gamma 0.9, lambda 0.8 (gamma * lambda = 0.72).
    // Env 0: no episode end.      delta = (1.4, 2.35, 3.3);  A2 = 3.3, A1 = 2.35 + 0.72 * 3.3,
    //                              A0 = 1.4 + 0.72 * A1.
    // Env 1: truncated after t=1 with V(final obs) = 10: delta1 = 2 + 0.9 * 10 - 1 = 10, the
    //        recursion stops there: A1 = 10, A0 = 1.4 + 0.72 * 10.
    // Env 2: terminated after t=1: delta1 = 2 - 1 = 1, A1 = 1, A0 = 1.4 + 0.72.
    auto r = torch::tensor({{1.0, 1.0, 1.0}, {2.0, 2.0, 2.0}, {3.0, 3.0, 3.0}}, torch::kFloat64);
    auto v = torch::tensor({{0.5, 0.5, 0.5}, {1.0, 1.0, 1.0}, {1.5, 1.5, 1.5}}, torch::kFloat64);
    auto nv = torch::tensor({{1.0, 1.0, 1.0}, {1.5, 10.0, 10.0}, {2.0, 2.0, 2.0}}, torch::kFloat64);
    auto term = torch::tensor({{0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, {0.0, 0.0, 0.0}}, torch::kFloat64);
    auto ended =
        torch::tensor({{0.0, 0.0, 0.0}, {0.0, 1.0, 1.0}, {0.0, 0.0, 0.0}}, torch::kFloat64);
    auto a = ppo::compute_gae(r, v, nv, term, ended, 0.9, 0.8);
    const double a1 = 2.35 + 0.72 * 3.3;
    const double expected[3][3] = {
        {1.4 + 0.72 * a1, 1.4 + 0.72 * 10, 1.4 + 0.72}, {a1, 10, 1}, {3.3, 3.3, 3.3}};
    for (int t = 0; t < 3; ++t)
        for (int n = 0; n < 3; ++n) CHECK(a[t][n].item<double>() == Approx(expected[t][n]));
}

TEST_CASE("PPO GAE infinite horizon: truncation only converges to the analytic value",
          "[ppo][gae]") {
    const double gamma = 0.99, v_star = 1.0 / (1.0 - gamma);  // value of reward 1 forever
    SECTION("no episode end: A_0 -> 1 / (1 - gamma) as the horizon grows (lambda 1, V = 0)") {
        const int T = 3000;
        auto zeros = torch::zeros({T, 1}, torch::kFloat64);
        auto a = ppo::compute_gae(torch::ones({T, 1}, torch::kFloat64), zeros, zeros, zeros, zeros,
                                  gamma, 1.0);
        CHECK(a[0][0].item<double>() == Approx(v_star).epsilon(1e-9));
        CHECK(a[T - 1][0].item<double>() == Approx(1.0));
    }
    SECTION("time limits every 200 steps, V = 0 but V(final obs) = 1 / (1 - gamma)") {
        // With lambda 1, the estimate at any step is sum_{k<n} gamma^k + gamma^n v* = v*
        // whatever the n steps left: exact only if the truncation bootstraps and cuts the sum.
        const int T = 1000;
        auto zeros = torch::zeros({T, 1}, torch::kFloat64);
        auto ended = torch::zeros({T, 1}, torch::kFloat64);
        auto nv = torch::zeros({T, 1}, torch::kFloat64);
        for (int t = 199; t < T; t += 200) ended[t][0] = 1.0, nv[t][0] = v_star;
        nv[T - 1][0] = v_star;  // the horizon's own bootstrap
        auto a = ppo::compute_gae(torch::ones({T, 1}, torch::kFloat64), zeros, nv, zeros, ended,
                                  gamma, 1.0);
        for (int t = 0; t < T; ++t) REQUIRE(a[t][0].item<double>() == Approx(v_star).epsilon(1e-9));
    }
    SECTION("V = v* everywhere: every advantage is zero, also at truncations (lambda 0.95)") {
        const int T = 600;
        auto v = torch::full({T, 1}, v_star, torch::kFloat64);
        auto zeros = torch::zeros({T, 1}, torch::kFloat64);
        auto ended = torch::zeros({T, 1}, torch::kFloat64);
        for (int t = 199; t < T; t += 200) ended[t][0] = 1.0;
        auto a =
            ppo::compute_gae(torch::ones({T, 1}, torch::kFloat64), v, v, zeros, ended, gamma, 0.95);
        CHECK(a.abs().max().item<double>() < 1e-9);
    }
}

TEST_CASE("PPO GAE terminated episodes: no bootstrap past the terminal state", "[ppo][gae]") {
    // Terminal every 200 steps with V = 0 and lambda 1: A_t = (1 - gamma^n) / (1 - gamma) with n
    // the steps left in the episode, whatever value the final observation is given.
    const double gamma = 0.99;
    const int T = 600;
    auto zeros = torch::zeros({T, 1}, torch::kFloat64);
    auto ended = torch::zeros({T, 1}, torch::kFloat64);
    auto nv = torch::zeros({T, 1}, torch::kFloat64);
    for (int t = 199; t < T; t += 200) ended[t][0] = 1.0, nv[t][0] = 1234.0;
    auto a =
        ppo::compute_gae(torch::ones({T, 1}, torch::kFloat64), zeros, nv, ended, ended, gamma, 1.0);
    for (int t = 0; t < T; ++t) {
        const int n = 200 - t % 200;
        REQUIRE(a[t][0].item<double>() == Approx((1 - std::pow(gamma, n)) / (1 - gamma)));
    }
}

TEST_CASE("PPO clipped objective and value loss match hand computations", "[ppo]") {
    // clip 0.2: terms min(rA, clip(r)A) = 0.5, min(1.5, 1.2) = 1.2, -1.1, min(-0.7, -0.8) = -0.8
    auto ratio = torch::tensor({0.5, 1.5, 1.1, 0.7}, torch::kFloat64).set_requires_grad(true);
    auto adv = torch::tensor({1.0, 1.0, -1.0, -1.0}, torch::kFloat64);
    auto loss = ppo::clipped_policy_loss(ratio, adv, 0.2);
    CHECK(loss.item<double>() == Approx(-(0.5 + 1.2 - 1.1 - 0.8) / 4));
    loss.backward();
    // Clipped terms pass no gradient; the others pass -A / 4.
    auto g = ratio.grad();
    CHECK(g[0].item<double>() == Approx(-0.25));
    CHECK(g[1].item<double>() == 0.0);
    CHECK(g[2].item<double>() == Approx(0.25));
    CHECK(g[3].item<double>() == 0.0);

    // Value clip 10 around V_old = 0: (1-2)^2 = 1 vs clipped 1; (20-0)^2 = 400 vs 10^2 = 100;
    // (-15+20)^2 = 25 vs (-10+20)^2 = 100: the larger of the two is kept.
    auto vl = ppo::clipped_value_loss(torch::tensor({1.0, 20.0, -15.0}, torch::kFloat64),
                                      torch::zeros({3}, torch::kFloat64),
                                      torch::tensor({2.0, 0.0, -20.0}, torch::kFloat64), 10.0);
    CHECK(vl.item<double>() == Approx((1.0 + 400.0 + 100.0) / 3));
    // Clip 0 is off: the plain mean squared error, (1 + 400 + 25) / 3.
    auto plain = ppo::clipped_value_loss(torch::tensor({1.0, 20.0, -15.0}, torch::kFloat64),
                                         torch::zeros({3}, torch::kFloat64),
                                         torch::tensor({2.0, 0.0, -20.0}, torch::kFloat64), 0.0);
    CHECK(plain.item<double>() == Approx((1.0 + 400.0 + 25.0) / 3));

    // KL estimate: mean((r - 1) - log r) for r = 2, 1.
    auto kl = ppo::approx_kl(torch::tensor({std::log(2.0), 0.0}, torch::kFloat64));
    CHECK(kl.item<double>() == Approx((1.0 - std::log(2.0)) / 2));
}

TEST_CASE("PPO stops after the epoch in which the KL target is exceeded", "[ppo]") {
    // 256-step rollouts in minibatches of 32 over 10 epochs: 80 minibatches without a stop.
    auto run = [](double lr, double target_kl) {
        PpoOptions o;
        o.on_policy().horizon(256);
        o.batch_size(32).epochs(10).lr(lr).target_kl(target_kl);
        auto env = acerac::testing::pendulum(1, 4);
        auto made = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 4), o);
        PpoAgent& agent = *made;
        acerac::Metrics m;
        while (m.empty()) acerac::testing::loop_step(agent, *env, &m);
        double minibatches = 0, kl = 0;
        for (auto& [k, v] : m.values) {
            if (k == "train/minibatches") minibatches = v;
            if (k == "train/approx_kl") kl = v;
        }
        return std::make_pair(minibatches, kl);
    };
    auto [all, kl_off] = run(3e-2, 0.0);
    CHECK(all == 80);
    CHECK(kl_off > 0.01);  // with this step-size the policy does leave the KL budget
    auto [stopped, kl_stop] = run(3e-2, 0.01);
    CHECK(stopped >= 8);                  // at least one whole epoch runs
    CHECK(std::fmod(stopped, 8.0) == 0);  // the check comes after each epoch of 8 minibatches
    CHECK(stopped < 80);
    CHECK(kl_stop > 0.01);  // the epoch's last minibatch triggered the stop
}

TEST_CASE("PPO clip_decay_steps: the ratio clip decays linearly to 0 over the env steps",
          "[ppo][schedule]") {
    // Rollouts of 64 steps (4 envs x 16) and a decay over 160 steps: the k-th update, 64k steps
    // observed, clips at 0.4 (1 - 64k / 160), floored at 0 from the third on, where every ratio
    // that moved counts as clipped.
    PpoOptions o;
    o.on_policy().horizon(64);
    o.batch_size(16).epochs(2).lr(1e-3).target_kl(0).clip(0.4).clip_decay_steps(160);
    auto env = acerac::testing::pendulum(4, 2);
    auto agent = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(4, 2), o);
    std::vector<double> clip, clipped;
    while (clip.size() < 4) {
        acerac::Metrics m;
        while (m.empty()) acerac::testing::loop_step(*agent, *env, &m);
        clip.push_back(m.get("train/clip_range"));
        clipped.push_back(m.get("train/clip_fraction"));
    }
    CHECK(clip[0] == Approx(0.4 * (1 - 64.0 / 160)).epsilon(1e-12));
    CHECK(clip[1] == Approx(0.4 * (1 - 128.0 / 160)).epsilon(1e-12));
    CHECK(clip[2] == 0.0);
    CHECK(clip[3] == 0.0);
    // 8 minibatches per update; only the first one's ratios can all be exactly 1.
    CHECK(clipped[2] >= 7.0 / 8 - 1e-6);
    INFO("clip fractions " << clipped[0] << ", " << clipped[1] << ", " << clipped[2]);
    CHECK(clipped[0] < 0.5);  // 0.21 at clip 0.24
    CHECK_THROWS_WITH(PpoOptions().clip_decay_steps(-1).validate(),
                      Catch::Contains("--clip-decay-steps"));
    // Without a schedule there is no clip_range metric and the clip stays.
    PpoOptions constant;
    constant.on_policy().horizon(64);
    auto plain = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(4, 2), constant);
    auto env2 = acerac::testing::pendulum(4, 2);
    acerac::Metrics m;
    while (m.empty()) acerac::testing::loop_step(*plain, *env2, &m);
    for (const auto& [key, value] : m.values) CHECK(key != "train/clip_range");
}

TEST_CASE("PPO adam_eps is the optimiser's: the first step moves the log-std by lr g / (|g| + eps)",
          "[ppo][adam]") {
    // One minibatch of the whole rollout and one epoch: a single Adam step from zero moments, in
    // which each parameter moves by lr * g / (|g| + eps) (bias-corrected m = g, v = g^2). With
    // eps 1e-8 the free log-std moves by the full step-size; with an eps far above |g| by much
    // less.
    auto first_move = [](double eps) {
        PpoOptions o;
        o.on_policy().horizon(64);
        o.batch_size(64).epochs(1).lr(1e-3).adam_eps(eps);
        auto env = acerac::testing::pendulum(1, 3);
        auto agent = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 3), o);
        const double before = agent->log_std()[0].item<double>();
        acerac::Metrics m;
        while (m.empty()) acerac::testing::loop_step(*agent, *env, &m);
        REQUIRE(m.get("train/minibatches") == 1);
        return std::abs(agent->log_std()[0].item<double>() - before);
    };
    CHECK(first_move(1e-8) == Approx(1e-3).epsilon(1e-3));
    CHECK(first_move(10.0) < 1e-4);
    CHECK_THROWS_WITH(PpoOptions().adam_eps(0).validate(), Catch::Contains("--adam-eps"));
}

TEST_CASE("PPO options reject bad values naming the flag", "[ppo]") {
    using Catch::Contains;
    CHECK_THROWS_WITH(PpoOptions().clip(0).validate(), Contains("--clip"));
    CHECK_THROWS_WITH(PpoOptions().gae_lambda(1.5).validate(), Contains("--gae-lambda"));
    CHECK_THROWS_WITH(PpoOptions().batch_size(4096).validate(),
                      Contains("--batch-size") && Contains("4096"));
    CHECK_THROWS_WITH(PpoOptions().target_kl(-1).validate(), Contains("--target-kl"));
    CHECK_THROWS_WITH(PpoOptions().reward_scale(0).validate(), Contains("--reward-scale"));
    CHECK_THROWS_WITH(PpoAgent(acerac::testing::pendulum_context(3, 0), PpoOptions()),
                      Contains("--horizon") && Contains("--num-envs"));
    CHECK_NOTHROW(PpoOptions().validate());
}

TEST_CASE("PPO save/load round trip gives identical actions and updates", "[ppo][checkpoint]") {
    PpoOptions o;
    o.on_policy().horizon(128);
    o.batch_size(32);
    // 300 steps: two updates done and a partial rollout that must survive the checkpoint.
    acerac::testing::check_round_trip<PpoAgent>(o, 300, 200);
}

TEST_CASE("PPO with one seed gives identical first 1000 steps", "[ppo][determinism]") {
    PpoOptions o;
    o.on_policy().horizon(256);
    o.batch_size(64);
    acerac::testing::check_determinism<PpoAgent>(o, 1000);
}

TEST_CASE("PPO learns Pendulum (acerac train, median of 3 seeds)", "[ppo][learning]") {
    acerac::testing::check_learns_pendulum("ppo", 100'000, 20'000, -400);
}

TEST_CASE("PPO with the adaptive KL penalty learns Pendulum (acerac train, median of 3 seeds)",
          "[ppo][learning][kl_penalty]") {
    // Pendulum.ini's target KL 0.1 becomes the penalty's target.
    acerac::testing::check_learns_pendulum("ppo", 100'000, 20'000, -400, "--kl-mode penalty");
}

namespace {

// Four hand-built steps: episode 1 ends truncated at t = 1, episode 2 terminated at t = 3. The
// advantages against GAE written out by hand, the truncation bootstrapping with V(final obs)
// unless bootstrap_at_truncation is false (then it counts as terminal).
void check_hand_built_advantages(bool bootstrap_at_truncation) {
    PpoOptions o;
    o.gamma(0.9).gae_lambda(0.8).reward_scale(2.0).bootstrap_at_truncation(bootstrap_at_truncation);
    auto agent = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 3), o);
    acerac::ReplayStorage rollout(4, 1, acerac::transition_fields(3, 1));
    torch::Generator gen = at::detail::createCPUGenerator(1);
    const std::vector<acerac::testing::HandStep> steps = {
        {1.f, false, false, true},
        {2.f, false, true, false},  // episode 1 ends truncated
        {3.f, false, false, true},
        {4.f, true, false, false}};  // episode 2 ends terminated
    std::vector<acerac::StepBatch> batches;
    for (const auto& h : steps) {
        batches.push_back(acerac::testing::hand_step(*agent, h, 3, gen));
        const auto& b = batches.back();
        rollout.add({{"obs", b.obs},
                     {"action", b.action},
                     {"reward", b.reward},
                     {"next_obs", b.next_obs},
                     {"terminated", b.terminated},
                     {"truncated", b.truncated},
                     {"episode_start", b.episode_start}});
    }
    const auto adv = agent->advantages(rollout);
    torch::NoGradGuard no_grad;
    auto v = [&](const torch::Tensor& x) { return agent->value()->forward(x).item<double>(); };
    const double g = 0.9, l = 0.8;
    double delta[4];
    for (int t = 0; t < 4; ++t) {
        const bool term = steps[t].terminated || (steps[t].truncated && !bootstrap_at_truncation);
        delta[t] =
            2.0 * steps[t].reward + (term ? 0.0 : g * v(batches[t].next_obs)) - v(batches[t].obs);
    }
    const double a3 = delta[3], a2 = delta[2] + g * l * a3, a1 = delta[1],
                 a0 = delta[0] + g * l * a1;
    CHECK(adv.advantages[0].item<double>() == Approx(a0).epsilon(1e-5));
    CHECK(adv.advantages[1].item<double>() == Approx(a1).epsilon(1e-5));
    CHECK(adv.advantages[2].item<double>() == Approx(a2).epsilon(1e-5));
    CHECK(adv.advantages[3].item<double>() == Approx(a3).epsilon(1e-5));
    CHECK(std::abs(g * v(batches[1].next_obs)) > 1e-6);  // the bootstrap term is not zero
}

}  // namespace

TEST_CASE(
    "PPO advantages of a hand-built rollout: truncation bootstraps V(final obs) and cuts "
    "the recursion, termination does not bootstrap",
    "[ppo][gae][truncation]") {
    check_hand_built_advantages(true);
}

TEST_CASE("PPO --bootstrap-at-truncation false: a time-limit end counts as terminal",
          "[ppo][gae][truncation]") {
    check_hand_built_advantages(false);
}

// ---------------------------------------------------------------------------------------------
// PPO as RLlib ran it: adaptive KL penalty, whole-batch advantage standardisation, log-std
// output by the policy network (docs/baselines.md#ppo-as-rllib-ran-it)
// ---------------------------------------------------------------------------------------------

namespace {

// The value of a metric in one update's metrics (NaN when absent).
double metric(const acerac::Metrics& m, const std::string& name) {
    for (const auto& [k, v] : m.values)
        if (k == name) return v;
    return std::nan("");
}

// Runs `acerac ARGS`; returns the exit status and stderr's lines.
std::pair<int, std::vector<std::string>> run_cli(const std::string& args) {
    namespace fs = std::filesystem;
    const fs::path err =
        fs::temp_directory_path() / ("acerac_ppo_cli_" + std::to_string(::getpid()) + ".err");
    const std::string cmd =
        std::string(ACERAC_CLI) + " " + args + " > /dev/null 2> " + err.string();
    const int status = std::system(cmd.c_str());
    std::vector<std::string> lines;
    std::ifstream in(err);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    fs::remove(err);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, lines};
}

PpoOptions penalty_options() {
    PpoOptions o;
    o.on_policy().horizon(256);
    o.batch_size(32).epochs(10).kl_mode("penalty");
    return o;
}

// Metrics of the first update of a fresh agent on Pendulum (seed 1, one env).
acerac::Metrics first_update(PpoAgent& agent) {
    auto env = acerac::testing::pendulum(1, 4);
    acerac::Metrics m;
    while (m.empty()) acerac::testing::loop_step(agent, *env, &m);
    return m;
}

}  // namespace

TEST_CASE("PPO adaptive KL coefficient follows RLlib's rule", "[ppo][kl_penalty]") {
    // target 0.01: above 2 * target (0.02) x1.5, below target / 2 (0.005) x0.5, else unchanged;
    // the bounds themselves leave it unchanged (strict comparisons).
    CHECK(ppo::adapt_kl_coeff(0.2, 0.03, 0.01) == Approx(0.3));
    CHECK(ppo::adapt_kl_coeff(0.2, 0.004, 0.01) == Approx(0.1));
    CHECK(ppo::adapt_kl_coeff(0.2, 0.01, 0.01) == 0.2);
    CHECK(ppo::adapt_kl_coeff(0.2, 0.02, 0.01) == 0.2);
    CHECK(ppo::adapt_kl_coeff(0.2, 0.005, 0.01) == 0.2);
    // A sequence of updates: 0.2 -> 0.3 -> 0.45 -> 0.225 -> 0.225 -> 0.3375.
    double c = 0.2;
    for (double kl : {0.05, 0.021, 0.001, 0.012, 1.0}) c = ppo::adapt_kl_coeff(c, kl, 0.01);
    CHECK(c == Approx(0.2 * 1.5 * 1.5 * 0.5 * 1.5));
}

TEST_CASE(
    "PPO Gaussian KL: closed form against Monte Carlo and a hand value, gradient by finite "
    "differences",
    "[ppo][kl_penalty]") {
    // By hand, 1-d: KL(N(0, 1) || N(1, 2^2)) = log 2 + (1 + 1) / 8 - 1/2.
    auto t = [](std::vector<double> v) { return torch::tensor(v, torch::kFloat64); };
    const double hand =
        ppo::gaussian_kl(t({0.0}), t({0.0}), t({1.0}), t({std::log(2.0)})).item<double>();
    CHECK(hand == Approx(std::log(2.0) + 0.25 - 0.5));

    // Monte Carlo, 3-d: E_p[log p(x) - log q(x)] with x ~ p, densities from the log-density.
    const auto mp = t({0.3, -1.0, 2.0}), lp = t({-0.5, 0.2, 0.0});
    const auto mq = t({0.1, -0.4, 2.5}), lq = t({-0.2, 0.0, 0.4});
    const int n = 400'000;
    torch::Generator gen = at::detail::createCPUGenerator(3);
    auto x = mp + torch::exp(lp) * torch::randn({n, 3}, gen, torch::kFloat64);
    auto log_ratio = ppo::gaussian_log_prob(mp, lp, x) - ppo::gaussian_log_prob(mq, lq, x);
    const double mc = log_ratio.mean().item<double>();
    const double se = log_ratio.std().item<double>() / std::sqrt(double(n));
    const double closed = ppo::gaussian_kl(mp.unsqueeze(0), lp, mq.unsqueeze(0), lq).item<double>();
    INFO("closed form " << closed << ", Monte Carlo " << mc << " +- " << se);
    CHECK(std::abs(closed - mc) < 4 * se);
    CHECK(closed > 0.1);  // far enough from zero for the comparison to mean something

    // The penalty term kl_coeff * mean_b KL(p_b || q_b) in the new policy's (mean, log-std):
    // autograd against central differences and against the closed-form derivatives
    // d/dm_q = (m_q - m_p) / s_q^2 and d/dlog s_q = 1 - (s_p^2 + (m_p - m_q)^2) / s_q^2, over B.
    const double coeff = 0.7;
    auto mean_p = torch::tensor({{0.3, -1.0}, {0.5, 0.1}}, torch::kFloat64);
    auto log_std_p = torch::tensor({{-0.5, 0.2}, {0.1, -0.3}}, torch::kFloat64);
    auto mean_q = torch::tensor({{0.1, -0.4}, {0.9, 0.0}}, torch::kFloat64).set_requires_grad(true);
    auto log_std_q =
        torch::tensor({{-0.2, 0.0}, {0.3, -0.1}}, torch::kFloat64).set_requires_grad(true);
    auto penalty = [&](const torch::Tensor& m, const torch::Tensor& l) {
        return coeff * ppo::gaussian_kl(mean_p, log_std_p, m, l).mean();
    };
    penalty(mean_q, log_std_q).backward();
    const double h = 1e-6;
    for (int b = 0; b < 2; ++b) {
        for (int j = 0; j < 2; ++j) {
            torch::NoGradGuard no_grad;
            auto dm = torch::zeros({2, 2}, torch::kFloat64);
            dm[b][j] = h;
            const double fd_mean = (penalty(mean_q + dm, log_std_q).item<double>() -
                                    penalty(mean_q - dm, log_std_q).item<double>()) /
                                   (2 * h);
            const double fd_log_std = (penalty(mean_q, log_std_q + dm).item<double>() -
                                       penalty(mean_q, log_std_q - dm).item<double>()) /
                                      (2 * h);
            const double m_p = mean_p[b][j].item<double>(), m_q = mean_q[b][j].item<double>();
            const double s_p = std::exp(log_std_p[b][j].item<double>());
            const double s_q = std::exp(log_std_q[b][j].item<double>());
            const double closed_mean = coeff / 2 * (m_q - m_p) / (s_q * s_q);
            const double closed_log_std =
                coeff / 2 * (1 - (s_p * s_p + (m_p - m_q) * (m_p - m_q)) / (s_q * s_q));
            CHECK(mean_q.grad()[b][j].item<double>() == Approx(fd_mean).epsilon(1e-6));
            CHECK(mean_q.grad()[b][j].item<double>() == Approx(closed_mean).epsilon(1e-9));
            CHECK(log_std_q.grad()[b][j].item<double>() == Approx(fd_log_std).epsilon(1e-6));
            CHECK(log_std_q.grad()[b][j].item<double>() == Approx(closed_log_std).epsilon(1e-9));
        }
    }
}

TEST_CASE(
    "PPO penalty mode: no early stop, the penalty holds the policy back, the coefficient "
    "adapts once per update",
    "[ppo][kl_penalty]") {
    // A large step-size, which leaves the KL budget (see the early-stop test above).
    auto run = [](double kl_coeff) {
        PpoOptions o = penalty_options();
        o.lr(3e-2).kl_coeff(kl_coeff);
        auto agent = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 4), o);
        const acerac::Metrics m = first_update(*agent);
        CHECK(metric(m, "train/minibatches") == 80);     // all 10 epochs of 8 minibatches
        CHECK(metric(m, "train/kl_coeff") == kl_coeff);  // the coefficient used in this update
        // Adapted after the update from the update's measured KL.
        CHECK(agent->kl_coeff() == ppo::adapt_kl_coeff(kl_coeff, metric(m, "train/kl"), 0.01));
        return metric(m, "train/kl");
    };
    const double kl_free = run(0.0), kl_held = run(100.0);
    INFO("measured KL without penalty " << kl_free << ", with coefficient 100 " << kl_held);
    CHECK(kl_free > 0.02);
    CHECK(kl_held < kl_free / 4);
}

TEST_CASE("PPO advantage standardisation over the batch and per minibatch on a hand-built batch",
          "[ppo][advantages]") {
    const std::vector<double> a = {1, 2, 3, 4, 10, 20, 30, 40};
    auto adv = torch::tensor(a, torch::kFloat64);
    // Whole batch, RLlib: (A - mean) / population std, mean 13.75.
    double mean = 0, ss = 0;
    for (double v : a) mean += v / a.size();
    for (double v : a) ss += (v - mean) * (v - mean);
    const double pop_std = std::sqrt(ss / a.size());
    auto batch = ppo::standardize_batch(adv);
    for (size_t i = 0; i < a.size(); ++i)
        CHECK(batch[i].item<double>() == Approx((a[i] - mean) / pop_std));
    // Per minibatch {1, 2, 3, 4} and {10, 20, 30, 40}: each half on its own, unbiased std
    // (sqrt(5/3) and 10 sqrt(5/3)), so both halves come out the same.
    const double s = std::sqrt(5.0 / 3.0);
    auto first = ppo::standardize_minibatch(adv.narrow(0, 0, 4));
    auto second = ppo::standardize_minibatch(adv.narrow(0, 4, 4));
    for (int i = 0; i < 4; ++i) {
        CHECK(first[i].item<double>() == Approx((a[i] - 2.5) / s));
        CHECK(second[i].item<double>() == Approx((a[4 + i] - 25.0) / (10 * s)));
        CHECK(first[i].item<double>() == Approx(second[i].item<double>()));
    }
    // Batch standardisation keeps the halves' difference: the second half is all positive.
    CHECK(batch[3].item<double>() < 0);
    CHECK(batch[4].item<double>() < 0);  // 10 < 13.75
    CHECK(batch[7].item<double>() > 1.5);
    // Equal advantages: RLlib's floor 1e-4 on the std gives zeros, not NaN.
    CHECK(
        ppo::standardize_batch(torch::full({5}, 3.0, torch::kFloat64)).abs().max().item<double>() ==
        0.0);
    // The option: the old boolean's values still read, anything else is refused.
    using ppo::AdvantageNorm;
    CHECK(ppo::parse_advantage_norm("batch") == AdvantageNorm::kBatch);
    CHECK(ppo::parse_advantage_norm("minibatch") == AdvantageNorm::kMinibatch);
    CHECK(ppo::parse_advantage_norm("none") == AdvantageNorm::kNone);
    CHECK(ppo::parse_advantage_norm("true") == AdvantageNorm::kMinibatch);
    CHECK(ppo::parse_advantage_norm("false") == AdvantageNorm::kNone);
    CHECK_THROWS_WITH(ppo::parse_advantage_norm("rollout"),
                      Catch::Contains("--advantage-norm") && Catch::Contains("rollout"));
}

TEST_CASE(
    "PPO state-dependent log-std: log-prob and entropy against an independent computation, "
    "and the log-std varies with the state",
    "[ppo][log_std]") {
    PpoOptions o;
    o.on_policy().horizon(256);
    o.batch_size(32).lr(1e-2).log_std("state").init_log_std(-0.5);
    auto agent = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 4), o);
    CHECK_FALSE(agent->log_std().defined());  // no free log-std parameter
    auto env = acerac::testing::pendulum(1, 4);
    for (int t = 0; t < 3 * 256; ++t) acerac::testing::loop_step(*agent, *env);  // three updates

    torch::NoGradGuard no_grad;
    torch::Generator gen = at::detail::createCPUGenerator(8);
    auto obs = torch::randn({64, 3}, gen, torch::kFloat32) * 2.0;
    const auto pi = agent->distribution(obs);
    REQUIRE(pi.log_std.sizes() == pi.mean.sizes());
    // The network's second output half, plus the initial offset.
    auto out = agent->policy()->forward(obs);
    CHECK(torch::allclose(pi.log_std, out.narrow(1, 1, 1) - 0.5));
    CHECK(pi.log_std.std().item<double>() > 1e-3);  // differs from state to state

    auto actions = torch::randn({64, 1}, gen, torch::kFloat32);
    auto log_prob = ppo::gaussian_log_prob(pi.mean, pi.log_std, actions);
    for (int b = 0; b < 64; ++b) {
        const double m = pi.mean[b][0].item<double>(),
                     s = std::exp(pi.log_std[b][0].item<double>());
        const double z = (actions[b][0].item<double>() - m) / s;
        const double expected = -0.5 * z * z - std::log(s) - 0.5 * std::log(2 * M_PI);
        CHECK(log_prob[b].item<double>() == Approx(expected).epsilon(1e-5));
    }
    // Entropy by Monte Carlo at one state, -E[log p(a)], against the closed form the loss uses.
    const auto m0 = pi.mean.narrow(0, 0, 1), l0 = pi.log_std.narrow(0, 0, 1);
    auto samples = m0.to(torch::kFloat64) + torch::exp(l0.to(torch::kFloat64)) *
                                                torch::randn({200'000, 1}, gen, torch::kFloat64);
    auto lp = ppo::gaussian_log_prob(m0.to(torch::kFloat64), l0.to(torch::kFloat64), samples);
    const double mc = -lp.mean().item<double>(), se = lp.std().item<double>() / std::sqrt(2e5);
    CHECK(std::abs(ppo::gaussian_entropy(l0).item<double>() - mc) < 4 * se);

    // Acting samples with the state's own std: the explored actions' spread at one state.
    const auto one = obs.narrow(0, 0, 1), start = torch::zeros({1}, torch::kBool);
    std::vector<torch::Tensor> explored;
    for (int i = 0; i < 4000; ++i)
        explored.push_back(agent->act(one, start, acerac::ActMode::kExplore));
    CHECK(torch::cat(explored).std().item<double>() ==
          Approx(std::exp(l0.item<double>())).epsilon(0.05));
}

TEST_CASE("PPO penalty mode save/load: the KL coefficient survives exactly",
          "[ppo][kl_penalty][checkpoint]") {
    PpoOptions o = penalty_options();
    o.on_policy().horizon(128);
    o.lr(3e-3);  // the policy moves enough for the coefficient to leave its start
    auto a = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 1), o);
    auto env = acerac::testing::pendulum(1, 11);
    for (int t = 0; t < 300; ++t) acerac::testing::loop_step(*a, *env);  // two updates
    CHECK(a->kl_coeff() != 0.2);  // adapted away from its start
    auto b = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 2), o);
    acerac::testing::copy_through_archive(*a, *b);
    CHECK(b->kl_coeff() == a->kl_coeff());
    // Everything continues identically (actions and every update's metrics, train/kl_coeff too),
    // also with the other RLlib options.
    acerac::testing::check_round_trip<PpoAgent>(o, 300, 300);
    o.log_std("state").advantage_norm("batch");
    acerac::testing::check_round_trip<PpoAgent>(o, 300, 300);
}

TEST_CASE("PPO RLlib options reject bad values naming the flag", "[ppo]") {
    using Catch::Contains;
    CHECK_THROWS_WITH(PpoOptions().kl_mode("nope").validate(),
                      Contains("--kl-mode") && Contains("nope"));
    CHECK_THROWS_WITH(PpoOptions().kl_mode("penalty").target_kl(0).validate(),
                      Contains("--target-kl"));
    CHECK_THROWS_WITH(PpoOptions().kl_coeff(-1).validate(), Contains("--kl-coeff"));
    CHECK_THROWS_WITH(PpoOptions().log_std("learned").validate(),
                      Contains("--log-std") && Contains("learned"));
    CHECK_THROWS_WITH(PpoOptions().advantage_norm("x").validate(), Contains("--advantage-norm"));
    CHECK_NOTHROW(
        PpoOptions().kl_mode("penalty").log_std("state").advantage_norm("batch").validate());
}

TEST_CASE("PPO CLI: a bad --kl-mode is one line and exit 2 - --config-set rllib is valid",
          "[ppo][cli]") {
    for (const std::string flag : {"--kl-mode", "--log-std", "--advantage-norm"}) {
        INFO(flag);
        auto [code, lines] = run_cli("train --algo ppo --env Pendulum --dry-run " + flag + " nope");
        CHECK(code == 2);
        REQUIRE(lines.size() == 1);
        CHECK_THAT(lines[0], Catch::Contains(flag) && Catch::Contains("nope"));
    }
    const std::filesystem::path dir =
        std::filesystem::path(__FILE__).parent_path().parent_path() / "configs" / "rllib";
    for (const char* env : {"Hopper", "Walker2D", "HalfCheetah", "Ant"}) {
        INFO(env);
        const auto file = dir / (std::string(env) + ".ini");
        REQUIRE(std::filesystem::exists(file));
        auto [code, lines] =
            run_cli("train --algo ppo --env " + std::string(env) + " --config-set rllib --dry-run");
        CHECK(code == 0);
        REQUIRE(lines.size() == 1);  // "dry run: ... (per-env defaults: <the set's file>)"
        CHECK_THAT(lines[0], Catch::Contains("rllib/" + std::string(env) + ".ini"));
    }
}

TEST_CASE("PPO zoo set: valid on the four envs, the clip decays on Hopper and Walker2D only",
          "[ppo][cli][schedule]") {
    // hyperparams/ppo.yml: clip_range lin_0.4 for Walker2D and Hopper, 0.4 for HalfCheetah, Ant.
    const std::filesystem::path dir =
        std::filesystem::path(__FILE__).parent_path().parent_path() / "configs" / "zoo";
    for (const std::string env : {"Hopper", "Walker2D", "HalfCheetah", "Ant"}) {
        INFO(env);
        auto [code, lines] =
            run_cli("train --algo ppo --env " + env + " --config-set zoo --dry-run");
        CHECK(code == 0);
        std::ifstream in(dir / (env + ".ini"));
        REQUIRE(in);
        bool decays = false;
        for (std::string line; std::getline(in, line);) {
            if (line.rfind("clip-decay-steps", 0) == 0) {
                decays = true;
                CHECK(line == "clip-decay-steps = 2000000");
            }
        }
        CHECK(decays == (env == "Hopper" || env == "Walker2D"));
    }
}

TEST_CASE("PPO normalisation: statistics two-pass exact - frozen in evaluation - checkpointed",
          "[ppo][normalization]") {
    PpoOptions o;
    o.on_policy().horizon(128);
    o.batch_size(32);
    o.on_policy().normalization().normalize_obs(true).normalize_reward(true);
    acerac::testing::check_normalization<PpoAgent>(o, o.gamma(), 250);
}

namespace {

PpoOptions gsde_options(int64_t sample_freq) {
    PpoOptions o;
    o.on_policy().horizon(16);
    o.batch_size(8);
    o.network().hidden({16, 16});
    o.noise().noise("gsde").sde_sample_freq(sample_freq).sde_log_std_init(-1.0);
    return o;
}

}  // namespace

TEST_CASE("PPO gSDE: the policy's Gaussian per state has variance sum_i z_i^2 sigma_ij^2",
          "[ppo][gsde]") {
    PpoOptions o = gsde_options(-1);
    auto agent = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 2), o);
    {
        torch::NoGradGuard no_grad;
        agent->gsde()->log_std().copy_(torch::linspace(-1.5, 0.5, 16).reshape({16, 1}));
    }
    torch::NoGradGuard no_grad;
    const torch::Tensor obs = torch::randn({3, 3});
    const PpoAgent::Distribution pi = agent->distribution(obs);
    const acerac::MlpOutput out = agent->policy()->forward_with_features(obs);
    const torch::Tensor sigma = agent->gsde()->log_std().exp();
    CHECK(torch::equal(pi.mean, out.output));
    for (int b = 0; b < 3; ++b) {
        double var = 1e-6;
        for (int i = 0; i < 16; ++i)
            var += std::pow(out.features[b][i].item<double>() * sigma[i][0].item<double>(), 2);
        INFO("state " << b);
        CHECK(pi.log_std[b][0].item<double>() == Approx(0.5 * std::log(var)).epsilon(1e-5));
    }
}

TEST_CASE("PPO gSDE acting: matrices drawn at each rollout start and every --sde-sample-freq",
          "[ppo][gsde]") {
    // 2 envs, horizon 16: rollouts of 8 rows; a draw at rows 0 and 4 of each (frequency 4), and
    // with -1 at row 0 only.
    for (int64_t freq : {4, -1}) {
        INFO("sde_sample_freq " << freq);
        auto agent = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(2, 3),
                                                  gsde_options(freq));
        auto env = acerac::testing::pendulum(2, 3);
        torch::Tensor previous;
        for (int t = 0; t < 20; ++t) {
            const torch::Tensor obs = env->obs().clone();
            const torch::Tensor a =
                agent->act(obs, env->episode_start(), acerac::ActMode::kExplore).clone();
            const torch::Tensor matrices = agent->gsde_acting()->matrices().clone();
            {
                torch::NoGradGuard no_grad;
                const acerac::MlpOutput out = agent->policy()->forward_with_features(obs);
                const torch::Tensor eps =
                    torch::bmm(out.features.unsqueeze(1), matrices).squeeze(1);
                CHECK(torch::allclose(a, out.output + eps, 1e-5, 1e-6));
            }
            const int row = t % 8;
            const bool drawn = row == 0 || (freq > 0 && row % freq == 0);
            INFO("step " << t);
            if (t > 0) CHECK(torch::equal(matrices, previous) == !drawn);
            previous = matrices;
            agent->observe(env->step(a));
            if (agent->ready_to_update()) agent->update();
        }
    }
}

TEST_CASE("PPO gSDE save/load round trip gives identical actions and updates",
          "[ppo][gsde][checkpoint]") {
    acerac::testing::check_round_trip<PpoAgent>(gsde_options(3), 300, 200);
}

TEST_CASE("PPO gSDE with a state-dependent log-std output is refused", "[ppo][gsde]") {
    PpoOptions o = gsde_options(-1);
    o.log_std("state");
    CHECK_THROWS_WITH(PpoAgent(acerac::testing::pendulum_context(1, 0), o),
                      Catch::Contains("--log-std state") && Catch::Contains("--noise gsde"));
}

TEST_CASE("PPO --init torch keeps LibTorch's initialisation, normc sets row norms", "[ppo][init]") {
    PpoOptions normc, torch_init;
    torch_init.init("torch");
    auto a = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 2), normc);
    auto b = acerac::make_agent<PpoAgent>(acerac::testing::pendulum_context(1, 2), torch_init);
    // normc: every output row of the first layer has norm 1, biases 0; LibTorch: uniform in
    // +-1/sqrt(fan_in) (fan_in 3: rows of norm about 0.6 at most), biases non-zero.
    const torch::Tensor wa = a->policy()->parameters()[0], wb = b->policy()->parameters()[0];
    CHECK(torch::allclose(wa.norm(2, 1), torch::ones({wa.size(0)}), 1e-5, 1e-5));
    CHECK(wb.abs().max().item<double>() <= 1.0 / std::sqrt(3.0) + 1e-6);
    CHECK(b->policy()->parameters()[1].abs().sum().item<double>() > 0.0);
    CHECK_THROWS_WITH(PpoOptions().init("xavier").validate(), Catch::Contains("--init"));
}
