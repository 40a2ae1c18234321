// AR(1) noise and its window matrices against independent constructions: the noise recursion
// written as a linear map of white noise, torch::linalg inverses, full-covariance normal
// log-densities, and the empirical statistics of simulated noise.
#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "acerac/core/noise/ar1.h"

namespace {

using acerac::Ar1Noise;

torch::Generator gen(uint64_t seed) { return at::detail::createCPUGenerator(seed); }

torch::TensorOptions f64() { return torch::TensorOptions().dtype(torch::kFloat64); }

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
    return (a - b).abs().max().item<double>();
}

// ξ_{t..t+n-1} as a linear map of independent unit-variance blocks, straight from eq. (4):
//   stationary start:  ξ_t = z_0,  ξ_{t+k} = α^k z_0 + √(1−α²) Σ_{1≤j≤k} α^{k−j} z_j
//   given ξ_{t-1}:     ξ_{t+k} = α^{k+1} ξ_{t-1} + √(1−α²) Σ_{0≤j≤k} α^{k−j} z_j
// so the time covariance is G Gᵀ (no formula for Λ is used).
torch::Tensor stationary_map(int64_t n, double a) {
    auto g = torch::zeros({n, n}, f64());
    for (int64_t k = 0; k < n; ++k) {
        g[k][0] = std::pow(a, k);
        for (int64_t j = 1; j <= k; ++j) g[k][j] = std::sqrt(1 - a * a) * std::pow(a, k - j);
    }
    return g;
}

torch::Tensor conditional_map(int64_t n, double a) {
    auto g = torch::zeros({n, n}, f64());
    for (int64_t k = 0; k < n; ++k)
        for (int64_t j = 0; j <= k; ++j) g[k][j] = std::sqrt(1 - a * a) * std::pow(a, k - j);
    return g;
}

const std::vector<double> kAlphas = {0.0, 0.3, 0.5, 0.9, 0.99};

}  // namespace

TEST_CASE("Lambda0, Lambda1 and b match the AR(1) recursion written as a linear map", "[ar1]") {
    for (double a : kAlphas) {
        for (int64_t n = 1; n <= 8; ++n) {
            INFO("alpha " << a << ", n " << n);
            auto g0 = stationary_map(n, a);
            auto g1 = conditional_map(n, a);
            CHECK(max_abs_diff(acerac::ar1_lambda0(n, a), g0.mm(g0.t())) < 1e-12);
            CHECK(max_abs_diff(acerac::ar1_lambda1(n, a), g1.mm(g1.t())) < 1e-12);
            // b: the coefficient of ξ_{t-1} in ξ_{t+k} is α^{k+1}.
            auto b = acerac::ar1_b(n, a);
            for (int64_t k = 0; k < n; ++k)
                CHECK(b[k].item<double>() == Approx(std::pow(a, k + 1)));
        }
    }
}

TEST_CASE("Omega0, B and Omega1 are the Kronecker forms with C = sigma^2 I", "[ar1]") {
    const double a = 0.6, sigma = 0.7;
    const int64_t n = 3, d = 2;
    auto om0 = acerac::ar1_omega0(n, a, sigma, d);
    auto om1 = acerac::ar1_omega1(n, a, sigma, d);
    auto bm = acerac::ar1_bmatrix(n, a, d);
    REQUIRE(om0.sizes() == torch::IntArrayRef({n * d, n * d}));
    REQUIRE(bm.sizes() == torch::IntArrayRef({n * d, d}));
    // Time-major blocks: entry (k·d + i, l·d + j) = α^|k−l| σ² [i == j].
    for (int64_t k = 0; k < n; ++k)
        for (int64_t l = 0; l < n; ++l)
            for (int64_t i = 0; i < d; ++i)
                for (int64_t j = 0; j < d; ++j) {
                    const double expect = i == j ? std::pow(a, std::abs(k - l)) * sigma * sigma : 0;
                    CHECK(om0[k * d + i][l * d + j].item<double>() == Approx(expect).margin(1e-15));
                }
    // Ω1 = Ω0 − B C Bᵀ: the conditional covariance is the joint one minus what ξ_{t-1} explains.
    auto c = torch::eye(d, f64()) * (sigma * sigma);
    CHECK(max_abs_diff(om1, om0 - bm.mm(c).mm(bm.t())) < 1e-12);
}

TEST_CASE("closed-form precisions equal torch::linalg inverses for n = 1..8", "[ar1]") {
    for (double a : kAlphas) {
        for (int64_t n = 1; n <= 8; ++n) {
            INFO("alpha " << a << ", n " << n);
            auto inv0 = torch::linalg::inv(acerac::ar1_lambda0(n, a));
            auto inv1 = torch::linalg::inv(acerac::ar1_lambda1(n, a));
            // α = 0.99 makes Λ nearly singular; compare relative to the entries' size.
            const double scale = 1.0 / (1 - a * a);
            CHECK(max_abs_diff(acerac::ar1_lambda0_inverse(n, a), inv0) < 1e-9 * scale);
            CHECK(max_abs_diff(acerac::ar1_lambda1_inverse(n, a), inv1) < 1e-9 * scale);
            // And they really are inverses: P Λ = I.
            CHECK(max_abs_diff(acerac::ar1_lambda1_inverse(n, a).mm(acerac::ar1_lambda1(n, a)),
                               torch::eye(n, f64())) < 1e-9);
        }
    }
}

TEST_CASE("prefix precisions are the zero-padded prefix inverses", "[ar1]") {
    const double a = 0.5;
    const int64_t window_length = 5;
    auto p = acerac::ar1_prefix_precisions(window_length, a);
    REQUIRE(p.p0.sizes() == torch::IntArrayRef({window_length, window_length, window_length}));
    for (int64_t m = 1; m <= window_length; ++m) {
        auto expect0 = torch::zeros({window_length, window_length}, f64());
        auto expect1 = torch::zeros({window_length, window_length}, f64());
        expect0.narrow(0, 0, m).narrow(1, 0, m).copy_(
            torch::linalg::inv(acerac::ar1_lambda0(m, a)));
        expect1.narrow(0, 0, m).narrow(1, 0, m).copy_(
            torch::linalg::inv(acerac::ar1_lambda1(m, a)));
        CHECK(max_abs_diff(p.p0[m - 1], expect0) < 1e-12);
        CHECK(max_abs_diff(p.p1[m - 1], expect1) < 1e-12);
    }
}

TEST_CASE("log density ratios match full-covariance multivariate normal log-densities", "[ar1]") {
    // The ratio of eq. (13) for a window with and without a predecessor, computed
    // (a) by ar1_prefix_quadratic_forms and (b) from the full Kronecker covariance Ω built by the
    // linear-map construction, its Cholesky factor and the complete normal log-density.
    torch::manual_seed(7);
    const double a = 0.5, sigma = 0.4;
    const int64_t window_length = 4, d = 3, batch = 6;
    auto prec = acerac::ar1_prefix_precisions(window_length, a);
    auto actions = torch::randn({batch, window_length, d}, f64()) * 0.5;
    auto mean_now = torch::randn({batch, window_length, d}, f64()) * 0.3;
    auto mean_then = torch::randn({batch, window_length, d}, f64()) * 0.3;
    auto xi_now = torch::randn({batch, d}, f64()) * sigma;   // ξ̂_{i-1} under θ now
    auto xi_then = torch::randn({batch, d}, f64()) * sigma;  // ξ_{i-1} at acting time
    auto has_prev = torch::tensor({1, 0, 1, 0, 1, 1}, torch::kBool);
    auto bvec = acerac::ar1_b(window_length, a).view({1, window_length, 1});
    auto hp = has_prev.to(torch::kFloat64).view({batch, 1, 1});
    auto x_now = actions - mean_now - bvec * xi_now.unsqueeze(1) * hp;
    auto x_then = actions - mean_then - bvec * xi_then.unsqueeze(1) * hp;
    auto log_ratio = -0.5 * acerac::ar1_prefix_quadratic_forms(x_now, has_prev, prec, sigma) +
                     0.5 * acerac::ar1_prefix_quadratic_forms(x_then, has_prev, prec, sigma);

    auto mvn_log_density = [](const torch::Tensor& x, const torch::Tensor& mu,
                              const torch::Tensor& cov) {
        auto l = torch::linalg::cholesky(cov);
        auto z = torch::linalg::solve_triangular(l, (x - mu).unsqueeze(1), /*upper=*/false,
                                                 /*left=*/true, /*unitriangular=*/false);
        const double k = static_cast<double>(x.size(0));
        return -0.5 * z.square().sum().item<double>() - l.diagonal().log().sum().item<double>() -
               0.5 * k * std::log(2 * M_PI);
    };
    for (int64_t r = 0; r < batch; ++r) {
        const bool prev = has_prev[r].item<bool>();
        for (int64_t n = 1; n <= window_length; ++n) {
            auto g = prev ? conditional_map(n, a) : stationary_map(n, a);
            auto cov = torch::kron(g.mm(g.t()), torch::eye(d, f64()) * (sigma * sigma));
            auto bm = torch::kron(acerac::ar1_b(n, a).unsqueeze(1), torch::eye(d, f64()));
            auto act = actions[r].narrow(0, 0, n).reshape({-1});
            // Conditional means A + Bⁿ ξ_{i-1} (eq. (7)) or unconditional A (eq. (6)).
            auto mu_now = mean_now[r].narrow(0, 0, n).reshape({-1});
            auto mu_then = mean_then[r].narrow(0, 0, n).reshape({-1});
            if (prev) {
                mu_now = mu_now + bm.mv(xi_now[r]);
                mu_then = mu_then + bm.mv(xi_then[r]);
            }
            const double expect =
                mvn_log_density(act, mu_now, cov) - mvn_log_density(act, mu_then, cov);
            INFO("row " << r << " n " << n);
            CHECK(log_ratio[r][n - 1].item<double>() ==
                  Approx(expect).epsilon(1e-10).margin(1e-10));
        }
    }
}

// The innovation sums of docs/acerac.md#closed-form-precisions.
TEST_CASE("quadratic forms equal the innovation sums", "[ar1]") {
    torch::manual_seed(3);
    const double a = 0.7, sigma = 0.5;
    const int64_t window_length = 5, d = 2;
    auto y = torch::randn({2, window_length, d}, f64());
    auto prec = acerac::ar1_prefix_precisions(window_length, a);
    auto q0 = acerac::ar1_prefix_quadratic_forms(y, torch::tensor({false, false}), prec, sigma);
    auto q1 = acerac::ar1_prefix_quadratic_forms(y, torch::tensor({true, true}), prec, sigma);
    for (int64_t n = 1; n <= window_length; ++n) {
        double s0 = 0, s1 = 0;
        for (int64_t k = 0; k < n; ++k) {
            auto prev = k > 0 ? y[0][k - 1] : torch::zeros({d}, f64());
            const double innov =
                (y[0][k] - a * prev).square().sum().item<double>() / (sigma * sigma);
            s1 += innov / (1 - a * a);
            s0 += k == 0 ? y[0][0].square().sum().item<double>() / (sigma * sigma)
                         : innov / (1 - a * a);
        }
        CHECK(q0[0][n - 1].item<double>() == Approx(s0).epsilon(1e-12));
        CHECK(q1[0][n - 1].item<double>() == Approx(s1).epsilon(1e-12));
    }
}

TEST_CASE("simulated AR(1) windows have covariance Omega0, regression B and residual Omega1",
          "[ar1][noise]") {
    const double a = 0.5, sigma = 0.4;
    const int64_t n = 4, d = 2, envs = 200000;
    Ar1Noise noise(envs, d, a, sigma, gen(11));
    auto start = torch::ones({envs}, torch::kBool);
    auto cont = torch::zeros({envs}, torch::kBool);
    // ξ_{t-1}, then the window ξ_t..ξ_{t+n-1}.
    auto prev = noise.sample(start).to(torch::kFloat64).clone();
    std::vector<torch::Tensor> steps;
    for (int64_t k = 0; k < n; ++k) steps.push_back(noise.sample(cont).to(torch::kFloat64).clone());
    auto window = torch::cat(steps, 1);  // [envs, n·d], time-major
    auto cov = window.t().mm(window) / envs;
    // Standard error of a covariance entry ≈ σ²·√(2/N) ≈ 5e-4; allow ~8 of them.
    const double tol = 4e-3;
    CHECK(max_abs_diff(cov, acerac::ar1_omega0(n, a, sigma, d)) < tol);
    // E[ξ̄ ξ_{t-1}ᵀ] = Bⁿ C, and the residual of ξ̄ − Bⁿ ξ_{t-1} has covariance Ω1.
    auto cross = window.t().mm(prev) / envs;
    auto c = torch::eye(d, f64()) * (sigma * sigma);
    CHECK(max_abs_diff(cross, acerac::ar1_bmatrix(n, a, d).mm(c)) < tol);
    auto resid = window - prev.mm(acerac::ar1_bmatrix(n, a, d).t());
    CHECK(max_abs_diff(resid.t().mm(resid) / envs, acerac::ar1_omega1(n, a, sigma, d)) < tol);
}

TEST_CASE("AR(1) noise: variance sigma^2, lag-k autocorrelation alpha^k, envs independent",
          "[ar1][noise]") {
    const double a = 0.8, sigma = 0.3;
    const int64_t envs = 400, steps = 2000, lag_max = 4;
    Ar1Noise noise(envs, 1, a, sigma, gen(5));
    auto cont = torch::zeros({envs}, torch::kBool);
    std::vector<torch::Tensor> xs;
    xs.push_back(noise.sample(torch::ones({envs}, torch::kBool)).to(torch::kFloat64).clone());
    for (int64_t t = 1; t < steps; ++t)
        xs.push_back(noise.sample(cont).to(torch::kFloat64).clone());
    auto x = torch::cat(xs, 1);  // [envs, steps]
    const double var = x.square().mean().item<double>();
    CHECK(var == Approx(sigma * sigma).epsilon(0.02));
    CHECK(std::abs(x.mean().item<double>()) < 0.005);
    for (int64_t k = 1; k <= lag_max; ++k) {
        const double c =
            (x.narrow(1, 0, steps - k) * x.narrow(1, k, steps - k)).mean().item<double>() / var;
        INFO("lag " << k);
        CHECK(c == Approx(std::pow(a, k)).margin(0.01));
    }
    // Different envs: cross-correlation ≈ 0 (pairs of neighbouring env columns, same time).
    const double cross =
        (x.narrow(0, 0, envs - 1) * x.narrow(0, 1, envs - 1)).mean().item<double>();
    CHECK(std::abs(cross / var) < 0.01);
}

TEST_CASE("AR(1) noise redraws only the envs that start an episode", "[ar1][noise]") {
    const double a = 0.95, sigma = 1.0;
    const int64_t envs = 50000;
    Ar1Noise noise(envs, 1, a, sigma, gen(9));
    noise.sample(torch::ones({envs}, torch::kBool));
    auto before = noise.state().to(torch::kFloat64).squeeze(1).clone();
    // Even envs start an episode, odd envs continue.
    auto start = torch::arange(envs) % 2 == 0;
    auto after = noise.sample(start).to(torch::kFloat64).squeeze(1).clone();
    auto even = torch::arange(0, envs, 2), odd = torch::arange(1, envs, 2);
    auto corr = [](const torch::Tensor& u, const torch::Tensor& v) {
        return ((u * v).mean() / (u.square().mean() * v.square().mean()).sqrt()).item<double>();
    };
    CHECK(std::abs(corr(before.index({even}), after.index({even}))) < 0.03);  // fresh draws
    CHECK(corr(before.index({odd}), after.index({odd})) == Approx(a).margin(0.01));
    // The fresh draws are N(0, σ²) themselves.
    CHECK(after.index({even}).square().mean().item<double>() ==
          Approx(sigma * sigma).epsilon(0.03));
}

TEST_CASE("AR(1) noise: the first step counts as an episode start - save/load continues it",
          "[ar1][noise]") {
    Ar1Noise a(3, 2, 0.5, 0.4, gen(1)), b(3, 2, 0.5, 0.4, gen(1));
    auto first_a = a.sample(torch::zeros({3}, torch::kBool)).clone();
    auto first_b = b.sample(torch::ones({3}, torch::kBool)).clone();
    CHECK(torch::equal(first_a, first_b));

    acerac::TensorArchive out;
    a.save(out, "n/");
    Ar1Noise c(3, 2, 0.5, 0.4, gen(999));
    c.load(acerac::TensorArchive::from_bytes(out.to_bytes(), "noise test"), "n/");
    auto cont = torch::tensor({false, true, false});
    for (int t = 0; t < 5; ++t) CHECK(torch::equal(a.sample(cont), c.sample(cont)));
}

TEST_CASE("AR(1) helpers reject bad input with clear messages", "[ar1]") {
    CHECK_THROWS_WITH(acerac::ar1_lambda0(0, 0.5), Catch::Contains("window length"));
    CHECK_THROWS_WITH(acerac::ar1_lambda1(3, 1.0), Catch::Contains("alpha"));
    CHECK_THROWS_AS(Ar1Noise(2, 1, 0.5, 0.0, gen(0)), std::invalid_argument);
    Ar1Noise n(2, 1, 0.5, 0.4, gen(0));
    CHECK_THROWS_AS(n.sample(torch::zeros({3}, torch::kBool)), std::invalid_argument);
}
