// The ACERAC agent: options, the losses' gradients against finite differences of an independent
// full-covariance implementation of eqs. (13)-(15) (docs/acerac.md#td-terms-and-soft-truncation),
// acting and storing, checkpoints, and learning Pendulum.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "acerac/algorithm/acerac_agent.h"
#include "acerac/algorithm/tests/acerac_test_support.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/vec_env.h"
#include "acerac/core/run/trainer.h"
#include "tests/support/agent_harness.h"

namespace {

namespace algo = acerac::algorithm;
using acerac::ActMode;
using acerac::make_agent;
using acerac::algorithm::AceracAgent;
using acerac::algorithm::AceracOptions;
using acerac::algorithm::testing::finite_differences;
using acerac::algorithm::testing::mvn_log_density;
using acerac::algorithm::testing::random_batch;
using acerac::algorithm::testing::small_net;
using acerac::algorithm::testing::window_covariance;
using acerac::testing::copy_batch;

acerac::AgentContext pendulum_context(int num_envs, uint64_t seed) {
    auto env = acerac::make_vec_env("Pendulum", acerac::EnvOptions{}, 1, 1);
    return {env->spec(), num_envs, seed};
}

// ---------- an independent implementation of one sample's ACERAC terms ----------

struct Reference {
    std::vector<std::vector<double>> td, psi, d;  // [row][n-1]
};

// Per-sample loops over rows and prefixes with full covariances, straight from the paper's Sec. 4.1
// (docs/acerac.md#actor-and-critic-updates).
Reference reference_terms(acerac::Mlp& actor, acerac::Mlp& critic, const algo::WindowBatch& w,
                          const algo::LossConstants& c) {
    torch::NoGradGuard no_grad;
    Reference out;
    const int64_t batch = w.obs.size(0), d = w.action.size(2);
    for (int64_t r = 0; r < batch; ++r) {
        const int64_t L = static_cast<int64_t>(w.valid[r].sum().item<double>());
        const bool prev = w.has_prev[r].item<double>() > 0;
        std::vector<double> tds, psis, ds;
        for (int64_t n = 1; n <= L; ++n) {
            auto cov = window_covariance(n, c.alpha, prev, c.sigma, d);
            auto a = w.action[r].narrow(0, 0, n).reshape({-1});
            auto mu_now = actor->forward(w.obs[r].narrow(0, 0, n)).reshape({-1}).clone();
            auto mu_then =
                w.mean[r].narrow(0, 0, n).reshape({-1}).clone();  // not a view: added to below
            if (prev) {
                auto xi_now = w.prev_action[r] - actor->forward(w.prev_obs[r].unsqueeze(0))[0];
                auto xi_then = w.prev_action[r] - w.prev_mean[r];
                for (int64_t k = 0; k < n; ++k) {
                    mu_now.narrow(0, k * d, d) += std::pow(c.alpha, k + 1) * xi_now;
                    mu_then.narrow(0, k * d, d) += std::pow(c.alpha, k + 1) * xi_then;
                }
            }
            const double rho =
                std::exp((mvn_log_density(a, mu_now, cov) - mvn_log_density(a, mu_then, cov))
                             .item<double>());
            const double psi = c.b * std::tanh(rho / c.b);
            double ret = 0;
            for (int64_t k = 0; k < n; ++k)
                ret += std::pow(c.gamma, k) * w.reward[r][k].item<double>();
            const double v_next =
                w.terminated[r][n - 1].item<double>() > 0
                    ? 0.0
                    : critic->forward(w.next_obs[r][n - 1].unsqueeze(0)).item<double>();
            const double v0 = critic->forward(w.obs[r][0].unsqueeze(0)).item<double>();
            const double td = ret + std::pow(c.gamma, n) * v_next - v0;
            tds.push_back(td);
            psis.push_back(psi);
            ds.push_back(td * psi);
        }
        out.td.push_back(tds);
        out.psi.push_back(psis);
        out.d.push_back(ds);
    }
    return out;
}

// F(θ) = mean_r [(1/L) Σ_n dⁿ ln φ(āⁿ; Āⁿ(θ) + η̄ⁿ, Ω2ⁿ) − L(s, θ)] with dⁿ and ξ̂ held fixed:
// the function whose gradient is the paper's Δθ (eq. 14).
double actor_objective(acerac::Mlp& actor, const algo::WindowBatch& w, const Reference& ref,
                       const std::vector<torch::Tensor>& xi_now, const algo::LossConstants& c) {
    torch::NoGradGuard no_grad;
    const int64_t batch = w.obs.size(0), d = w.action.size(2);
    double total = 0;
    for (int64_t r = 0; r < batch; ++r) {
        const int64_t L = static_cast<int64_t>(ref.d[r].size());
        const bool prev = w.has_prev[r].item<double>() > 0;
        auto means = actor->forward(w.obs[r].narrow(0, 0, L));
        double sum = 0;
        for (int64_t n = 1; n <= L; ++n) {
            auto mu = means.narrow(0, 0, n).reshape({-1}).clone();
            if (prev)
                for (int64_t k = 0; k < n; ++k)
                    mu.narrow(0, k * d, d) += std::pow(c.alpha, k + 1) * xi_now[r];
            auto cov = window_covariance(n, c.alpha, prev, c.sigma, d);
            sum +=
                ref.d[r][n - 1] *
                mvn_log_density(w.action[r].narrow(0, 0, n).reshape({-1}), mu, cov).item<double>();
        }
        double penalty = 0;
        for (int64_t k = 0; k < L; ++k)
            for (int64_t j = 0; j < d; ++j) {
                const double excess = std::abs(means[k][j].item<double>()) - 1.0;
                if (excess > 0) penalty += excess * excess;
            }
        total += sum / L - c.bound_penalty * penalty / L;
    }
    return total / batch;
}

// G(ν) = mean_r V(s_i; ν) (1/L) Σ_n dⁿ with dⁿ fixed: the potential of Δν (eq. 15).
double critic_objective(acerac::Mlp& critic, const algo::WindowBatch& w, const Reference& ref) {
    torch::NoGradGuard no_grad;
    const int64_t batch = w.obs.size(0);
    double total = 0;
    for (int64_t r = 0; r < batch; ++r) {
        double dsum = 0;
        for (double x : ref.d[r]) dsum += x;
        total += critic->forward(w.obs[r][0].unsqueeze(0)).item<double>() * dsum / ref.d[r].size();
    }
    return total / batch;
}

}  // namespace

TEST_CASE("ACERAC options: paper defaults validate, bad values name the flag",
          "[acerac][options]") {
    AceracOptions o;
    CHECK(o.noise().noise() == "ar1");
    CHECK(o.noise().noise_alpha() == 0.5);
    CHECK(o.window_length() == 4);
    CHECK(o.b() == 2.0);
    CHECK(o.noise().noise_std() == 0.4);
    CHECK(o.actor_lr() == 3e-5);
    CHECK(o.critic_lr() == 6e-5);
    CHECK(o.off_policy().buffer_size() == 1'000'000);
    CHECK(o.off_policy().batch_size() == 256);
    CHECK(o.off_policy().gradient_steps() == 1);
    CHECK(o.off_policy().learning_starts() == 1000);
    CHECK(o.gamma() == 0.99);
    CHECK(o.bound_penalty() == 1e-3);
    CHECK(o.network().hidden() == std::vector<int64_t>{256, 256});
    CHECK(o.network().activation() == "tanh");
    CHECK_NOTHROW(o.validate());
    auto with_noise = [](const acerac::NoiseOptions& n) { return AceracOptions().noise(n); };
    CHECK_THROWS_WITH(with_noise(acerac::NoiseOptions().noise_alpha(1.0)).validate(),
                      Catch::Contains("--noise-alpha") && Catch::Contains("1"));
    CHECK_THROWS_WITH(with_noise(acerac::NoiseOptions().noise_alpha(-0.1)).validate(),
                      Catch::Contains("--noise-alpha"));
    CHECK_THROWS_WITH(with_noise(acerac::NoiseOptions().noise_alpha(std::nan(""))).validate(),
                      Catch::Contains("--noise-alpha"));
    CHECK_THROWS_WITH(AceracOptions().window_length(0).validate(),
                      Catch::Contains("--window-length") && Catch::Contains("0"));
    CHECK_THROWS_WITH(with_noise(acerac::NoiseOptions().noise_std(0)).validate(),
                      Catch::Contains("--noise-std"));
    CHECK_THROWS_WITH(AceracOptions().b(-1).validate(), Catch::Contains("--b "));
    CHECK_THROWS_WITH(AceracOptions().actor_lr(0).validate(), Catch::Contains("--actor-lr"));
    CHECK_THROWS_WITH(AceracOptions().critic_lr(-1).validate(), Catch::Contains("--critic-lr"));
    using acerac::OffPolicyOptions;
    auto with = [](const OffPolicyOptions& off) { return AceracOptions().off_policy(off); };
    CHECK_THROWS_WITH(with(OffPolicyOptions().buffer_size(0)).validate(),
                      Catch::Contains("--buffer-size"));
    CHECK_THROWS_WITH(with(OffPolicyOptions().batch_size(0)).validate(),
                      Catch::Contains("--batch-size"));
    CHECK_THROWS_WITH(with(OffPolicyOptions().gradient_steps(0)).validate(),
                      Catch::Contains("--gradient-steps"));
    CHECK_THROWS_WITH(with(OffPolicyOptions().learning_starts(-1)).validate(),
                      Catch::Contains("--learning-starts"));
    CHECK_THROWS_WITH(AceracOptions().gamma(1.5).validate(), Catch::Contains("--gamma"));
    CHECK_THROWS_WITH(AceracOptions().bound_penalty(-1).validate(),
                      Catch::Contains("--bound-penalty"));
    CHECK_THROWS_WITH(AceracOptions().network(acerac::NetworkOptions().hidden({})).validate(),
                      Catch::Contains("--hidden"));
    CHECK_THROWS_WITH(AceracOptions().network(acerac::NetworkOptions().hidden({64, 0})).validate(),
                      Catch::Contains("--hidden"));
    CHECK_THROWS_WITH(
        AceracOptions().network(acerac::NetworkOptions().activation("gelu")).validate(),
        Catch::Contains("--activation") && Catch::Contains("gelu"));
    CHECK_THROWS_WITH(AceracOptions().adam_eps(0).validate(), Catch::Contains("--adam-eps"));
}

TEST_CASE("ACERAC noise: any Markov process with its alpha in the densities - colored refused",
          "[acerac][options][noise]") {
    using acerac::NoiseOptions;
    auto ctx = pendulum_context(2, 3);
    struct Case {
        NoiseOptions noise;
        double alpha;
    };
    // Pendulum's control dt is 0.05 s, so ou with θ = 10/s has α = exp(−0.5).
    for (const Case& c : {Case{NoiseOptions().noise("white").noise_std(0.3), 0.0},
                          Case{NoiseOptions().noise("ar1").noise_alpha(0.8), 0.8},
                          Case{NoiseOptions().noise("ou").noise_theta(10), std::exp(-0.5)}}) {
        INFO(c.noise.noise());
        auto agent = make_agent<AceracAgent>(
            ctx, AceracOptions().noise(c.noise).network(acerac::NetworkOptions().hidden({8})));
        CHECK(agent->loss_constants().alpha == Approx(c.alpha).epsilon(1e-12));
        CHECK(agent->noise().name() == c.noise.noise());
        // The window precisions are the process's own (row 1: the two-step prefix).
        CHECK(torch::allclose(agent->precisions().p1[1].narrow(0, 0, 2).narrow(1, 0, 2),
                              (agent->noise().conditional_precision(2) *
                               (agent->noise().sigma() * agent->noise().sigma()))
                                  .to(torch::kFloat32)));
    }
    for (const char* name : {"pink", "colored"}) {
        CHECK_THROWS_WITH(AceracOptions().noise(NoiseOptions().noise(name)).validate(),
                          Catch::Contains("--noise must be white, ar1 or ou, a Markov process") &&
                              Catch::Contains(name));
    }
}

TEST_CASE("ACERAC TD, psi and both gradients match an independent full-covariance version",
          "[acerac][gradients]") {
    torch::manual_seed(42);
    const int64_t batch = 7, window_length = 3, obs_dim = 3, d = 2;
    algo::LossConstants c{0.6, 0.5, 0.9, 2.0, 0.3};
    auto actor = small_net(obs_dim, d);
    auto critic = small_net(obs_dim, 1);
    auto w = random_batch(actor, batch, window_length, obs_dim, d, c.sigma);
    auto precisions = acerac::ar1_prefix_precisions(window_length, c.alpha);

    auto losses = algo::acerac_losses(actor, critic, w, precisions, c);
    REQUIRE(losses.penalty.item<double>() > 0);  // the bound penalty is exercised
    const Reference ref = reference_terms(actor, critic, w, c);
    for (int64_t r = 0; r < batch; ++r)
        for (size_t n = 1; n <= ref.d[r].size(); ++n) {
            INFO("row " << r << " n " << n);
            CHECK(losses.td[r][n - 1].item<double>() == Approx(ref.td[r][n - 1]).epsilon(1e-10));
            CHECK(losses.psi[r][n - 1].item<double>() == Approx(ref.psi[r][n - 1]).epsilon(1e-10));
            CHECK(losses.d[r][n - 1].item<double>() == Approx(ref.d[r][n - 1]).epsilon(1e-10));
        }
    // Padding contributes nothing (the 1e30 rewards there did not leak in).
    CHECK(std::isfinite(losses.actor.item<double>()));
    CHECK(std::isfinite(losses.critic.item<double>()));

    actor->zero_grad();
    critic->zero_grad();
    (losses.actor + losses.critic).backward();

    std::vector<torch::Tensor> xi_now;
    {
        torch::NoGradGuard no_grad;
        for (int64_t r = 0; r < batch; ++r)
            xi_now.push_back(w.prev_action[r] - actor->forward(w.prev_obs[r].unsqueeze(0))[0]);
    }
    auto fd_actor =
        finite_differences(actor, [&] { return actor_objective(actor, w, ref, xi_now, c); });
    auto fd_critic = finite_differences(critic, [&] { return critic_objective(critic, w, ref); });
    auto actor_params = actor->parameters();
    auto critic_params = critic->parameters();
    double max_ref = 0;
    for (size_t i = 0; i < actor_params.size(); ++i) {
        // loss = −F, so ∇loss = −∇F.
        CHECK(torch::allclose(actor_params[i].grad(), -fd_actor[i], 1e-6, 1e-7));
        max_ref = std::max(max_ref, fd_actor[i].abs().max().item<double>());
    }
    for (size_t i = 0; i < critic_params.size(); ++i)
        CHECK(torch::allclose(critic_params[i].grad(), -fd_critic[i], 1e-6, 1e-7));
    CHECK(max_ref > 1e-3);  // the comparison is not between zeros
}

TEST_CASE("ACERAC acting: explore adds AR(1) noise and stores A(s) - deterministic leaves it alone",
          "[acerac][act]") {
    auto ctx = pendulum_context(3, 5);
    AceracOptions o;
    o.network().hidden({16});
    o.off_policy().buffer_size(100).learning_starts(10);
    auto made_agent = make_agent<AceracAgent>(ctx, o), made_twin = make_agent<AceracAgent>(ctx, o);
    AceracAgent &agent = *made_agent, &twin = *made_twin;
    // Same weights for the twin.
    {
        torch::NoGradGuard g;
        auto p = agent.actor()->parameters(), q = twin.actor()->parameters();
        for (size_t i = 0; i < p.size(); ++i) q[i].copy_(p[i]);
    }
    auto env = acerac::make_vec_env("Pendulum", acerac::EnvOptions{}, 3, 1);
    env->reset(1);
    auto obs = env->obs().clone();
    auto start = env->episode_start().clone();
    auto a = agent.act(obs, start, ActMode::kExplore);
    auto b = twin.act(obs, start, ActMode::kExplore);
    CHECK(torch::equal(a, b));
    auto mean = agent.act(obs, start, ActMode::kDeterministic);
    {
        torch::NoGradGuard g;
        CHECK(torch::equal(mean, agent.actor()->forward(obs)));
    }
    // ξ = a − A(s), the noise state, and it is N(0, σ²)-sized.
    CHECK(torch::allclose(a - mean, agent.noise().state(), 1e-6, 1e-6));
    const auto& batch = env->step(a);
    agent.observe(batch);
    CHECK(torch::equal(agent.replay().field("action")[0], a));
    CHECK(torch::allclose(agent.replay().field("mean")[0], mean));
    CHECK(torch::equal(agent.replay().field("episode_start")[0], start));
    // Deterministic calls with any batch size in between do not change what exploration does.
    auto noise_before = agent.noise().state().clone();
    agent.act(torch::randn({7, ctx.spec.obs_dim}), torch::ones({7}, torch::kBool),
              ActMode::kDeterministic);
    CHECK(torch::equal(agent.noise().state(), noise_before));
    twin.observe(batch);
    auto obs2 = env->obs().clone();
    auto start2 = env->episode_start().clone();
    CHECK(torch::equal(agent.act(obs2, start2, ActMode::kExplore),
                       twin.act(obs2, start2, ActMode::kExplore)));
    CHECK_FALSE(agent.ready_to_update());
}

TEST_CASE("ACERAC save/load: a loaded agent continues identically", "[acerac][checkpoint]") {
    auto ctx = pendulum_context(2, 3);
    AceracOptions o;
    o.network().hidden({32, 32});
    o.actor_lr(1e-3).critic_lr(1e-3);
    o.off_policy().buffer_size(400).batch_size(16).learning_starts(40);
    auto made = make_agent<AceracAgent>(ctx, o);
    AceracAgent& agent = *made;
    auto env = acerac::make_vec_env("Pendulum", acerac::EnvOptions{}, 2, 1);
    env->reset(11);
    for (int t = 0; t < 220; ++t) {  // past an episode end (200 steps) and the ring's wrap (200)
        auto obs = env->obs().clone();
        auto start = env->episode_start().clone();
        auto action = agent.act(obs, start, ActMode::kExplore);
        agent.observe(env->step(action));
        if (agent.ready_to_update()) agent.update();
    }
    REQUIRE(agent.gradient_steps_done() > 100);
    acerac::TensorArchive out;
    agent.save(out);
    const std::string buffer = out.to_bytes();
    // A fresh agent with another seed (other weights, noise and sampler streams) then the load.
    auto made_restored = make_agent<AceracAgent>(pendulum_context(2, 777), o);
    AceracAgent& restored = *made_restored;
    restored.load(acerac::TensorArchive::from_bytes(buffer, "acerac test"));
    CHECK(restored.env_steps() == agent.env_steps());
    for (int t = 0; t < 60; ++t) {
        auto obs = env->obs().clone();
        auto start = env->episode_start().clone();
        auto action = agent.act(obs, start, ActMode::kExplore);
        auto batch = copy_batch(env->step(action));
        agent.observe(batch);
        auto m1 = agent.update();
        auto action2 = restored.act(obs, start, ActMode::kExplore);
        restored.observe(batch);
        auto m2 = restored.update();
        REQUIRE(torch::equal(action, action2));
        for (size_t i = 0; i < m1.values.size(); ++i)
            REQUIRE(m1.values[i].second == m2.values[i].second);
    }
    auto p = agent.critic()->parameters(), q = restored.critic()->parameters();
    for (size_t i = 0; i < p.size(); ++i) CHECK(torch::equal(p[i], q[i]));
}

TEST_CASE("ACERAC update on two threads gives exactly the one-thread result", "[acerac][threads]") {
    // The actor's and the critic's halves run concurrently with update_threads 2; nothing they
    // compute may depend on it (no shared state, no order effect).
    AceracOptions o;
    o.network().hidden({64, 64});
    o.off_policy().buffer_size(600).batch_size(64).learning_starts(50);
    auto [serial, threaded] = acerac::testing::check_threads_identical<AceracAgent>(o);
    CHECK(acerac::testing::same_parameters(*serial->actor(), *threaded->actor()));
    CHECK(acerac::testing::same_parameters(*serial->critic(), *threaded->critic()));
}

TEST_CASE(
    "ACERAC on a hand-built replay: windows stop at episode ends - terminated gives V = 0, "
    "truncated bootstraps V(final obs)",
    "[acerac][truncation]") {
    AceracOptions o;
    o.network().hidden({16});
    o.off_policy().buffer_size(10).learning_starts(1);
    auto made = make_agent<AceracAgent>(pendulum_context(1, 2), o);
    AceracAgent& agent = *made;
    // Episode A: rows 0-1, terminated at row 1. Episode B: rows 2-4, truncated at row 4.
    const auto windows = algo::testing::terminated_then_truncated(agent);
    CHECK(windows.length[0].item<int64_t>() == 2);  // rows 0-1, stops after the termination
    CHECK(windows.length[1].item<int64_t>() == 2);  // rows 3-4, stops after the truncation
    CHECK_FALSE(windows.has_prev[0].item<bool>());  // row 0 starts its episode
    CHECK(windows.has_prev[1].item<bool>());        // row 2 precedes row 3 in episode B
    const auto batch = algo::gather_window_batch(agent.replay(), windows);
    const auto terms = algo::critic_terms(agent.critic(), batch);
    torch::NoGradGuard no_grad;
    const auto next_obs = agent.replay().field("next_obs");
    const double v_final = agent.critic()->forward(next_obs[4]).item<double>();
    CHECK(terms.value_next[0][1].item<double>() == 0.0);  // terminal: no bootstrap
    CHECK(terms.value_next[1][1].item<double>() == Approx(v_final).epsilon(1e-6));
    CHECK(std::abs(v_final) > 1e-6);  // the bootstrap value is not trivially zero
    // The n-step TD of the truncated window: r_3 + γ r_4 + γ² V(final obs) − V(s_3).
    const auto losses = algo::acerac_losses(agent.actor(), agent.critic(), batch,
                                            agent.precisions(), agent.loss_constants());
    const double g = agent.loss_constants().gamma;
    const double v3 = agent.critic()->forward(agent.replay().field("obs")[3]).item<double>();
    CHECK(losses.td[1][1].item<double>() == Approx(4.0 + g * 5.0 + g * g * v_final - v3));
    CHECK(losses.td[0][1].item<double>() ==
          Approx(1.0 + g * 2.0 -
                 agent.critic()->forward(agent.replay().field("obs")[0]).item<double>()));
}

TEST_CASE("ACERAC normalisation: statistics two-pass exact - frozen in evaluation - checkpointed",
          "[acerac][normalization]") {
    AceracOptions o;
    o.network().hidden({32, 32});
    o.off_policy().buffer_size(1000).batch_size(16).learning_starts(400);
    o.off_policy().normalization().normalize_obs(true).normalize_reward(true);
    acerac::testing::check_normalization<AceracAgent>(o, o.gamma(), 250);
}
