// ACERAC's later variant (critic = noise-value, docs/acerac.md#the-noise-value-critic-variant):
// the TD, ψ and both gradients against finite differences of an independent per-sample
// implementation with full covariances, the TD on a hand-built replay (terminated / truncated),
// checkpoints, the two-thread update, its option and its config files through the CLI.
#include <sys/wait.h>
#include <torch/torch.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "acerac/algorithm/acerac_agent.h"
#include "acerac/algorithm/noise_value_critic.h"
#include "acerac/algorithm/tests/acerac_test_support.h"
#include "tests/support/agent_harness.h"

namespace {

namespace algo = acerac::algorithm;
using acerac::make_agent;
using acerac::algorithm::AceracAgent;
using acerac::algorithm::AceracOptions;
using acerac::algorithm::testing::finite_differences;
using acerac::algorithm::testing::mvn_log_density;
using acerac::algorithm::testing::random_batch;
using acerac::algorithm::testing::small_net;
using acerac::algorithm::testing::window_covariance;

// W(s, u) of one sample, straight from the definition: the critic on the concatenation.
double w_value(acerac::Mlp& critic, const torch::Tensor& obs, const torch::Tensor& u) {
    return critic->forward(torch::cat({obs, u}).unsqueeze(0)).item<double>();
}

// One row's terms, computed with loops and the full L-step covariance of the window.
struct RowReference {
    int64_t length = 0;
    bool prev = false;
    double td = 0, psi = 0, d = 0;
    torch::Tensor xi_prev_now;  // a_{i-1} − A(s_{i-1}; θ) at the reference θ (held fixed)
    torch::Tensor u_start;      // the critic's input at s_i (held fixed)
};

std::vector<RowReference> reference_rows(acerac::Mlp& actor, acerac::Mlp& critic,
                                         const algo::WindowBatch& w, const algo::LossConstants& c) {
    torch::NoGradGuard no_grad;
    std::vector<RowReference> rows;
    const int64_t batch = w.obs.size(0), d = w.action.size(2);
    for (int64_t r = 0; r < batch; ++r) {
        RowReference ref;
        const int64_t L = static_cast<int64_t>(w.valid[r].sum().item<double>());
        ref.length = L;
        ref.prev = w.has_prev[r].item<double>() > 0;
        ref.xi_prev_now = w.prev_action[r] - actor->forward(w.prev_obs[r].unsqueeze(0))[0];
        const auto a0_mean = actor->forward(w.obs[r][0].unsqueeze(0))[0];
        ref.u_start = ref.prev ? a0_mean + c.alpha * ref.xi_prev_now : w.action[r][0].clone();
        // The density ratio of the whole window of L steps.
        auto a = w.action[r].narrow(0, 0, L).reshape({-1});
        auto mu_now = actor->forward(w.obs[r].narrow(0, 0, L)).reshape({-1}).clone();
        auto mu_then = w.mean[r].narrow(0, 0, L).reshape({-1}).clone();
        if (ref.prev) {
            const auto xi_then = w.prev_action[r] - w.prev_mean[r];
            for (int64_t k = 0; k < L; ++k) {
                mu_now.narrow(0, k * d, d) += std::pow(c.alpha, k + 1) * ref.xi_prev_now;
                mu_then.narrow(0, k * d, d) += std::pow(c.alpha, k + 1) * xi_then;
            }
        }
        auto cov = window_covariance(L, c.alpha, ref.prev, c.sigma, d);
        const double rho = std::exp(
            (mvn_log_density(a, mu_now, cov) - mvn_log_density(a, mu_then, cov)).item<double>());
        ref.psi = c.b * std::tanh(rho / c.b);
        // TD: Σ γ^k c r_k + γ^L W(s_{i+L}, u_{i+L}) − W(s_i, u_i).
        double ret = 0;
        for (int64_t k = 0; k < L; ++k)
            ret += std::pow(c.gamma, k) * c.reward_scale * w.reward[r][k].item<double>();
        double w_next = 0;
        if (w.terminated[r][L - 1].item<double>() == 0) {
            const auto s_next = w.next_obs[r][L - 1];
            const auto xi_last =
                w.action[r][L - 1] - actor->forward(w.obs[r][L - 1].unsqueeze(0))[0];
            const auto u_next = actor->forward(s_next.unsqueeze(0))[0] + c.alpha * xi_last;
            w_next = w_value(critic, s_next, u_next);
        }
        ref.td = ret + std::pow(c.gamma, L) * w_next - w_value(critic, w.obs[r][0], ref.u_start);
        ref.d = ref.td * ref.psi;
        rows.push_back(ref);
    }
    return rows;
}

// F(θ) = mean_r [(d/L) ln φ(ā; Ā(θ) + η̄, Ω2^L) + γ^L W(s_{i+L}, u_{i+L}(θ)) ψ − L(s, θ)], with d,
// ψ and ξ̂_{i-1} held fixed: the potential of the actor's Δθ.
double actor_objective(acerac::Mlp& actor, acerac::Mlp& critic, const algo::WindowBatch& w,
                       const std::vector<RowReference>& refs, const algo::LossConstants& c) {
    torch::NoGradGuard no_grad;
    const int64_t d = w.action.size(2);
    double total = 0;
    for (size_t r = 0; r < refs.size(); ++r) {
        const RowReference& ref = refs[r];
        const int64_t L = ref.length;
        auto means = actor->forward(w.obs[r].narrow(0, 0, L));
        auto mu = means.reshape({-1}).clone();
        if (ref.prev)
            for (int64_t k = 0; k < L; ++k)
                mu.narrow(0, k * d, d) += std::pow(c.alpha, k + 1) * ref.xi_prev_now;
        auto cov = window_covariance(L, c.alpha, ref.prev, c.sigma, d);
        const double log_phi =
            mvn_log_density(w.action[r].narrow(0, 0, L).reshape({-1}), mu, cov).item<double>();
        double bootstrap = 0;
        if (w.terminated[r][L - 1].item<double>() == 0) {
            const auto s_next = w.next_obs[r][L - 1];
            const auto u_next = actor->forward(s_next.unsqueeze(0))[0] +
                                c.alpha * (w.action[r][L - 1] - means[L - 1]);
            bootstrap = std::pow(c.gamma, L) * w_value(critic, s_next, u_next) * ref.psi;
        }
        double penalty = 0;
        for (int64_t k = 0; k < L; ++k)
            for (int64_t j = 0; j < d; ++j) {
                const double excess = std::abs(means[k][j].item<double>()) - 1.0;
                if (excess > 0) penalty += excess * excess;
            }
        total += ref.d / L * log_phi + bootstrap - c.bound_penalty * penalty / L;
    }
    return total / static_cast<double>(refs.size());
}

// G(ν) = mean_r W(s_i, u_i; ν) d / L with d and u_i fixed: the potential of Δν.
double critic_objective(acerac::Mlp& critic, const algo::WindowBatch& w,
                        const std::vector<RowReference>& refs) {
    torch::NoGradGuard no_grad;
    double total = 0;
    for (size_t r = 0; r < refs.size(); ++r)
        total += w_value(critic, w.obs[r][0], refs[r].u_start) * refs[r].d / refs[r].length;
    return total / static_cast<double>(refs.size());
}

AceracOptions noise_value_options() {
    AceracOptions o;
    o.critic("noise-value")
        .window_length(2)
        .network(acerac::NetworkOptions().hidden({32, 32}))
        .actor_lr(1e-3)
        .critic_lr(1e-3);
    o.off_policy().buffer_size(400).batch_size(16).learning_starts(40);
    return o;
}

// `acerac ARGS`, stdout and stderr to files; returns the exit code and stderr's lines.
struct CliResult {
    int exit_code = -1;
    std::vector<std::string> stderr_lines;
};

CliResult run_cli(const std::string& args) {
    namespace fs = std::filesystem;
    const fs::path err =
        fs::temp_directory_path() / ("acerac_nv_cli_" + std::to_string(::getpid()));
    const std::string cmd =
        std::string(ACERAC_CLI) + " " + args + " > /dev/null 2> " + err.string();
    const int status = std::system(cmd.c_str());
    CliResult out;
    out.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::ifstream in(err);
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) out.stderr_lines.push_back(line);
    fs::remove(err);
    return out;
}

std::string config_path(const std::string& env) {
    return std::string(ACERAC_SOURCE_DIR) + "/acerac/algorithm/configs/noise-value/" + env + ".ini";
}

}  // namespace

TEST_CASE("ACERAC critic option: value by default, noise-value accepted, anything else refused",
          "[acerac][noise-value][options]") {
    CHECK(AceracOptions().critic() == "value");
    CHECK_FALSE(AceracOptions().noise_value_critic());
    CHECK_NOTHROW(AceracOptions().critic("noise-value").validate());
    CHECK_THROWS_WITH(
        AceracOptions().critic("nope").validate(),
        Catch::Contains("--critic must be value or noise-value") && Catch::Contains("nope"));
    // The critic W(s, u) takes the action-sized u beside the observation.
    auto ctx = acerac::testing::pendulum_context(1, 1);
    auto nv = make_agent<AceracAgent>(
        ctx, AceracOptions().critic("noise-value").network(acerac::NetworkOptions().hidden({8})));
    auto v =
        make_agent<AceracAgent>(ctx, AceracOptions().network(acerac::NetworkOptions().hidden({8})));
    CHECK(nv->critic()->parameters()[0].size(1) == ctx.spec.obs_dim + ctx.spec.act_dim);
    CHECK(v->critic()->parameters()[0].size(1) == ctx.spec.obs_dim);
}

TEST_CASE("ACERAC noise-value: TD, psi and both gradients match an independent version",
          "[acerac][noise-value][gradients]") {
    torch::manual_seed(7);
    const int64_t batch = 7, window_length = 3, obs_dim = 3, d = 2;
    algo::LossConstants c{0.6, 0.5, 0.9, 2.0, 0.3};
    c.reward_scale = 0.7;
    auto actor = small_net(obs_dim, d);
    auto critic = small_net(obs_dim + d, 1);
    // Rows: lengths {3, 1, 2, 3, 2, 3, 1}, predecessors {1, 0, 1, 1, 0, 0, 1}; row 2 ends in a
    // terminal state after 2 steps, row 6 after 1. Rows 2 and 6 are shorter than τ with a
    // predecessor: only the L-step precision gives the reference's density there.
    auto w = random_batch(actor, batch, window_length, obs_dim, d, c.sigma);
    auto precisions = acerac::ar1_prefix_precisions(window_length, c.alpha);

    auto losses = algo::noise_value_losses(actor, critic, w, precisions, c);
    REQUIRE(losses.penalty.item<double>() > 0);  // the bound penalty is exercised
    const auto refs = reference_rows(actor, critic, w, c);
    for (int64_t r = 0; r < batch; ++r) {
        INFO("row " << r);
        CHECK(losses.td[r].item<double>() == Approx(refs[r].td).epsilon(1e-10));
        CHECK(losses.psi[r].item<double>() == Approx(refs[r].psi).epsilon(1e-10));
        CHECK(losses.d[r].item<double>() == Approx(refs[r].d).epsilon(1e-10));
        CHECK(std::abs(refs[r].psi - 2 * std::tanh(0.5)) > 1e-3);  // the ratios are not 1
    }
    CHECK(std::isfinite(losses.actor.item<double>()));  // the 1e30 padding rewards stayed out
    CHECK(std::isfinite(losses.critic.item<double>()));

    // Each loss differentiates only its own network's parameters, as the update does.
    auto actor_params = actor->parameters();
    auto critic_params = critic->parameters();
    actor->zero_grad();
    critic->zero_grad();
    losses.actor.backward({}, c10::nullopt, false, at::TensorList(actor_params));
    losses.critic.backward();

    auto fd_actor =
        finite_differences(actor, [&] { return actor_objective(actor, critic, w, refs, c); });
    auto fd_critic = finite_differences(critic, [&] { return critic_objective(critic, w, refs); });
    double max_ref = 0;
    for (size_t i = 0; i < actor_params.size(); ++i) {
        CHECK(torch::allclose(actor_params[i].grad(), -fd_actor[i], 1e-6, 1e-7));
        max_ref = std::max(max_ref, fd_actor[i].abs().max().item<double>());
    }
    for (size_t i = 0; i < critic_params.size(); ++i)
        CHECK(torch::allclose(critic_params[i].grad(), -fd_critic[i], 1e-6, 1e-7));
    CHECK(max_ref > 1e-3);  // the comparison is not between zeros

    // The actor's term through the critic is part of that gradient and is not negligible:
    // without it the gradient differs.
    std::vector<RowReference> no_bootstrap = refs;
    for (auto& ref : no_bootstrap) ref.psi = 0;  // the bootstrap term's weight; d is kept
    auto fd_bootstrap = finite_differences(actor, [&] {
        return actor_objective(actor, critic, w, refs, c) -
               actor_objective(actor, critic, w, no_bootstrap, c);
    });
    double bootstrap_grad = 0;
    for (const auto& g : fd_bootstrap)
        bootstrap_grad = std::max(bootstrap_grad, g.abs().max().item<double>());
    CHECK(bootstrap_grad > 1e-3);
}

TEST_CASE(
    "ACERAC noise-value on a hand-built replay: terminated gives W = 0, truncated bootstraps "
    "W(final obs, u)",
    "[acerac][noise-value][truncation]") {
    AceracOptions o;
    o.critic("noise-value").network(acerac::NetworkOptions().hidden({16}));
    o.off_policy().buffer_size(10).learning_starts(1);
    auto made = make_agent<AceracAgent>(acerac::testing::pendulum_context(1, 2), o);
    AceracAgent& agent = *made;
    // Episode A: rows 0-1, terminated at row 1. Episode B: rows 2-4, truncated at row 4.
    const auto windows = algo::testing::terminated_then_truncated(agent);
    REQUIRE(windows.length[0].item<int64_t>() == 2);
    REQUIRE(windows.length[1].item<int64_t>() == 2);
    const auto batch = algo::gather_window_batch(agent.replay(), windows);
    const auto losses = algo::noise_value_losses(agent.actor(), agent.critic(), batch,
                                                 agent.precisions(), agent.loss_constants());
    torch::NoGradGuard no_grad;
    const auto& replay = agent.replay();
    const auto obs = replay.field("obs"), next_obs = replay.field("next_obs"),
               action = replay.field("action");
    auto A = [&](const torch::Tensor& s) { return agent.actor()->forward(s.view({1, -1}))[0]; };
    auto W = [&](const torch::Tensor& s, const torch::Tensor& u) {
        return agent.critic()
            ->forward(torch::cat({s.view({-1}), u.view({-1})}).unsqueeze(0))
            .item<double>();
    };
    const double g = agent.loss_constants().gamma, alpha = agent.loss_constants().alpha;
    // Window 0 starts episode A: u_0 = a_0; it ends terminated, so no bootstrap.
    const double w0 = W(obs[0], action[0]);
    CHECK(losses.td[0].item<double>() == Approx(1.0 + g * 2.0 - w0).epsilon(1e-5));
    // Window 1 (rows 3-4) has the predecessor row 2: u_3 = A(s_3) + α (a_2 − A(s_2)). It ends
    // truncated: bootstrap with u_5 = A(s'_4) + α (a_4 − A(s_4)) at the true final obs s'_4.
    const double w3 = W(obs[3], A(obs[3]) + alpha * (action[2][0] - A(obs[2])));
    const double w_final = W(next_obs[4], A(next_obs[4]) + alpha * (action[4][0] - A(obs[4])));
    CHECK(std::abs(w_final) > 1e-6);  // the bootstrap value is not trivially zero
    CHECK(losses.td[1].item<double>() ==
          Approx(4.0 + g * 5.0 + g * g * w_final - w3).epsilon(1e-5));
}

TEST_CASE("ACERAC noise-value save/load: a loaded agent continues identically",
          "[acerac][noise-value][checkpoint]") {
    // Past an episode end (200 steps) and the ring's wrap (400 rows).
    acerac::testing::check_round_trip<AceracAgent>(noise_value_options(), 450, 80);
}

TEST_CASE("ACERAC noise-value update on two threads gives exactly the one-thread result",
          "[acerac][noise-value][threads]") {
    auto [serial, threaded] =
        acerac::testing::check_threads_identical<AceracAgent>(noise_value_options());
    CHECK(acerac::testing::same_parameters(*serial->actor(), *threaded->actor()));
    CHECK(acerac::testing::same_parameters(*serial->critic(), *threaded->critic()));
}

TEST_CASE("acerac train --critic nope: one line naming it, exit 2", "[acerac][noise-value][cli]") {
    namespace fs = std::filesystem;
    const fs::path run_dir =
        fs::temp_directory_path() / ("acerac_nv_nope_" + std::to_string(::getpid()));
    const auto r =
        run_cli("train --algo acerac --env Pendulum --critic nope --run-dir " + run_dir.string());
    CHECK(r.exit_code == 2);
    REQUIRE(r.stderr_lines.size() == 1);
    CHECK_THAT(r.stderr_lines[0], Catch::Contains("--critic") && Catch::Contains("nope"));
    CHECK_FALSE(fs::exists(run_dir));
}

TEST_CASE("the noise-value config files are valid for acerac train",
          "[acerac][noise-value][configs]") {
    for (const char* env : {"Hopper", "Walker2D", "HalfCheetah", "Ant", "Pendulum"}) {
        INFO(env);
        REQUIRE(std::filesystem::exists(config_path(env)));
        const auto r = run_cli("train --algo acerac --env " + std::string(env) + " --config " +
                               config_path(env) + " --buffer-size 1000 --dry-run");
        INFO((r.stderr_lines.empty() ? "" : r.stderr_lines[0]));
        CHECK(r.exit_code == 0);
    }
}
