// The exploration noise processes of acerac/core/noise/ against independent computations: closed
// forms (α^k, σ²), Monte Carlo estimates of window covariances with tolerances from their
// standard errors, the periodogram's log-log slope, and the process's behaviour at restarts,
// under seeds and across a checkpoint (docs/noise.md).
#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>
#include <vector>

#include "acerac/core/noise/ar1.h"
#include "acerac/core/noise/colored.h"
#include "acerac/core/noise/noise.h"

namespace {

using acerac::ColoredNoise;
using acerac::make_noise;
using acerac::NoiseOptions;
using acerac::NoiseProcess;
using acerac::NoiseReset;

torch::Generator gen(uint64_t seed) { return at::detail::createCPUGenerator(seed); }

torch::Tensor falses(int64_t n) { return torch::zeros({n}, torch::kBool); }
torch::Tensor trues(int64_t n) { return torch::ones({n}, torch::kBool); }

// steps samples of every env without restarts after the first: [envs, steps, dim] float64.
torch::Tensor run(NoiseProcess& noise, int64_t steps) {
    std::vector<torch::Tensor> xs;
    for (int64_t t = 0; t < steps; ++t) {
        xs.push_back(noise.sample(t == 0 ? trues(noise.num_envs()) : falses(noise.num_envs()))
                         .to(torch::kFloat64)
                         .clone());
    }
    return torch::stack(xs, 1);
}

// Empirical covariance of the rows of x [samples, m], the mean known to be zero. An entry's
// standard error is at most σ²·√(2/samples) (Var(x_i x_j) <= 2σ⁴ for Gaussians of variance σ²);
// the tests allow 5 of them.
torch::Tensor empirical_covariance(const torch::Tensor& x) {
    return x.t().mm(x) / static_cast<double>(x.size(0));
}

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) {
    return (a - b).abs().max().item<double>();
}

std::unique_ptr<NoiseProcess> noise_of(const NoiseOptions& o, int envs, int64_t dim, uint64_t seed,
                                       double dt = 0.0165, int64_t episode = 1000) {
    return make_noise(o, envs, dim, dt, episode, gen(seed));
}

}  // namespace

TEST_CASE(
    "ou noise is AR(1) with alpha = exp(-theta dt): variance sigma^2, autocorrelation alpha^k",
    "[noise]") {
    const double theta = 20.0, dt = 0.05, sigma = 0.5;
    const double alpha = std::exp(-theta * dt);  // 0.368
    auto noise =
        noise_of(NoiseOptions().noise("ou").noise_theta(theta).noise_std(sigma), 400, 1, 3, dt);
    REQUIRE(noise->markov() != nullptr);
    CHECK(noise->markov()->alpha() == Approx(alpha).epsilon(1e-14));
    auto x = run(*noise, 1000).squeeze(2);  // [400, 1000]
    const double var = x.square().mean().item<double>();
    // 4e5 samples with an integrated correlation time (1+α)/(1−α) ≈ 2.2: relative SE ≈ 0.3%.
    CHECK(var == Approx(sigma * sigma).epsilon(0.015));
    for (int64_t k = 1; k <= 4; ++k) {
        const int64_t n = x.size(1) - k;
        const double c = (x.narrow(1, 0, n) * x.narrow(1, k, n)).mean().item<double>() / var;
        INFO("lag " << k);
        CHECK(c == Approx(std::pow(alpha, k)).margin(0.01));
    }
    // θ is per second: at a K times finer step the per-step correlation is α^(1/K).
    auto fine = noise_of(NoiseOptions().noise("ou").noise_theta(theta), 1, 1, 3, dt / 3);
    CHECK(std::pow(fine->markov()->alpha(), 3) == Approx(alpha).epsilon(1e-12));
}

TEST_CASE("white noise: i.i.d. N(0, sigma^2), the AR(1) window matrices at alpha 0", "[noise]") {
    auto noise = noise_of(NoiseOptions().noise("white").noise_std(0.3), 2000, 2, 4);
    auto x = run(*noise, 8);  // [2000, 8, 2]
    auto window = x.select(2, 0);
    const double n = 2000.0, tol = 5 * 0.09 * std::sqrt(2.0 / n);
    CHECK(max_abs_diff(empirical_covariance(window), torch::eye(8, torch::kFloat64) * 0.09) < tol);
    const auto* m = noise->markov();
    REQUIRE(m != nullptr);
    CHECK(m->alpha() == 0.0);
    CHECK(torch::equal(m->window_covariance(4), torch::eye(4, torch::kFloat64) * 0.09));
    CHECK(torch::equal(m->conditional_mean(4), torch::zeros({4}, torch::kFloat64)));
}

TEST_CASE("Markov window likelihoods: precisions invert the covariances, Monte Carlo agrees",
          "[noise]") {
    const double alpha = 0.7, sigma = 0.6;
    acerac::Ar1Noise noise(20000, 1, alpha, sigma, gen(8));
    for (int64_t n : {1, 3, 6}) {
        INFO("n " << n);
        const auto eye = torch::eye(n, torch::kFloat64);
        CHECK(max_abs_diff(noise.window_precision(n).mm(noise.window_covariance(n)), eye) < 1e-12);
        CHECK(max_abs_diff(noise.conditional_precision(n).mm(noise.conditional_covariance(n)),
                           eye) < 1e-12);
    }
    // 20k envs: one predecessor and a window of 5 each.
    auto x = run(noise, 6).squeeze(2);  // [20000, 6]
    auto prev = x.select(1, 0).unsqueeze(1), window = x.narrow(1, 1, 5);
    const double tol = 5 * sigma * sigma * std::sqrt(2.0 / 20000);
    CHECK(max_abs_diff(empirical_covariance(window), noise.window_covariance(5)) < tol);
    // The regression on the previous sample is bⁿ, and the residual has the conditional covariance.
    auto b = noise.conditional_mean(5).unsqueeze(0);  // [1, 5]
    auto cross = window.t().mm(prev).squeeze(1) / 20000.0 / (sigma * sigma);
    CHECK(max_abs_diff(cross, b.squeeze(0)) < 5 * std::sqrt(2.0 / 20000));
    auto resid = window - prev.mm(b);
    CHECK(max_abs_diff(empirical_covariance(resid), noise.conditional_covariance(5)) < tol);
}

TEST_CASE("colored autocovariance: exact for the FFT construction, beta 0 is white", "[noise]") {
    // β = 0: flat spectrum, r(h) = σ² δ_h.
    auto r0 = acerac::colored_autocovariance(16, 0.0, 0.5);
    CHECK(r0[0].item<double>() == Approx(0.25));
    CHECK(r0.narrow(0, 1, 15).abs().max().item<double>() < 1e-14);
    // Circular and symmetric, variance σ² at lag 0, decreasing towards the chunk's middle for β >
    // 0.
    for (double beta : {0.5, 1.0, 2.0}) {
        for (int64_t n : {1, 2, 7, 64}) {
            INFO("beta " << beta << " n " << n);
            auto r = acerac::colored_autocovariance(n, beta, 0.3);
            CHECK(r[0].item<double>() == Approx(0.09).epsilon(1e-12));
            for (int64_t h = 1; h < n; ++h)
                CHECK(r[h].item<double>() == Approx(r[n - h].item<double>()).margin(1e-12));
            if (n > 2) CHECK(r[1].item<double>() > r[n / 2].item<double>());
        }
    }
}

TEST_CASE("colored noise: window covariances inside and across chunks match Monte Carlo",
          "[noise]") {
    const int64_t envs = 20000, chunk = 16, m = 7, offset = 12;  // crosses the boundary at 16
    const double sigma = 0.4;
    for (double beta : {1.0, 2.0}) {
        INFO("beta " << beta);
        ColoredNoise noise(envs, 1, beta, chunk, sigma, gen(21));
        auto x = run(noise, offset + m).squeeze(2);  // [envs, 19]
        const double tol = 5 * sigma * sigma * std::sqrt(2.0 / envs);
        // Inside one chunk: stationary Toeplitz r(|i − j|), at any position of the chunk.
        CHECK(max_abs_diff(empirical_covariance(x.narrow(1, 3, m)), noise.window_covariance(m)) <
              tol);
        // From position 12 on: 4 samples of this chunk, then 3 of an independent next one.
        auto across = noise.window_covariance(m, offset);
        CHECK(max_abs_diff(empirical_covariance(x.narrow(1, offset, m)), across) < tol);
        CHECK(across[0][6].item<double>() == 0.0);
        CHECK(across[0][3].item<double>() > 0.0);
        // The stationary variance σ² at every position.
        CHECK(max_abs_diff(x.square().mean(0),
                           torch::full({offset + m}, sigma * sigma, torch::kFloat64)) < tol);
    }
}

TEST_CASE("colored noise: the periodogram falls as 1/f^beta (log-log slope -beta)", "[noise]") {
    const int64_t chunk = 512, envs = 64, dim = 2;
    for (double beta : {0.0, 1.0, 2.0}) {
        INFO("beta " << beta);
        ColoredNoise noise(envs, dim, beta, chunk, 1.0, gen(5));
        auto x = run(noise, chunk);  // one chunk per env and dimension: [64, 512, 2]
        auto power = torch::fft::rfft(x, c10::nullopt, 1)
                         .abs()
                         .square()
                         .mean(std::vector<int64_t>{0, 2});  // [257]
        // Fit log P = c − β' log f over the bins strictly between DC and Nyquist.
        auto k = torch::arange(1, chunk / 2, torch::kFloat64);
        auto lx = k.log(), ly = power.narrow(0, 1, chunk / 2 - 1).log();
        auto xc = lx - lx.mean();
        const double slope = ((xc * (ly - ly.mean())).sum() / xc.square().sum()).item<double>();
        // 128 spectra averaged: each bin's log-mean has a standard deviation of about 0.09.
        CHECK(slope == Approx(-beta).margin(0.05));
    }
}

TEST_CASE("noise processes: envs are independent", "[noise]") {
    for (const char* name : {"ar1", "pink"}) {
        INFO(name);
        auto noise =
            noise_of(NoiseOptions().noise(name).noise_alpha(0.9).noise_chunk(64), 2000, 1, 6);
        auto x = run(*noise, 64).squeeze(2);  // [2000, 64]
        // Neighbouring env columns at the same time and one step apart.
        const double c0 = (x.narrow(0, 0, 1999) * x.narrow(0, 1, 1999)).mean().item<double>();
        const double c1 =
            (x.narrow(0, 0, 1999).narrow(1, 0, 63) * x.narrow(0, 1, 1999).narrow(1, 1, 63))
                .mean()
                .item<double>();
        // Standard error ≈ σ² · √(correlation time / 128k) < 0.01.
        CHECK(std::abs(c0) < 0.03);
        CHECK(std::abs(c1) < 0.03);
    }
}

TEST_CASE("reset rule: at-episode-start restarts the envs that start, never does not", "[noise]") {
    const int64_t envs = 20000;
    auto start = torch::arange(envs) % 2 == 0;  // even envs start an episode
    auto even = torch::arange(0, envs, 2), odd = torch::arange(1, envs, 2);
    auto corr = [](const torch::Tensor& u, const torch::Tensor& v) {
        return ((u * v).mean() / (u.square().mean() * v.square().mean()).sqrt()).item<double>();
    };
    for (const char* name : {"ar1", "pink"}) {
        for (const char* rule : {"at-episode-start", "never"}) {
            INFO(name << " " << rule);
            auto noise = noise_of(
                NoiseOptions().noise(name).noise_alpha(0.9).noise_chunk(32).noise_reset(rule), envs,
                1, 2);
            noise->sample(trues(envs));
            auto before = noise->last().squeeze(1).to(torch::kFloat64).clone();
            auto after = noise->sample(start).squeeze(1).to(torch::kFloat64).clone();
            // The continuing envs keep their lag-1 correlation either way.
            const double kept = corr(before.index({odd}), after.index({odd}));
            CHECK(kept > 0.4);  // ar1: 0.9; pink in a 32-chunk: r(1)/r(0) = 0.57
            const double restarted = corr(before.index({even}), after.index({even}));
            if (std::string(rule) == "never") {
                CHECK(restarted == Approx(kept).margin(0.03));
            } else {
                CHECK(std::abs(restarted) < 0.03);  // a fresh stationary draw
            }
            if (std::string(name) == "pink") {
                auto* colored = dynamic_cast<const ColoredNoise*>(noise.get());
                REQUIRE(colored != nullptr);
                const int64_t pos = colored->position()[0].item<int64_t>();
                CHECK(pos == (std::string(rule) == "never" ? 2 : 1));
            }
        }
    }
}

TEST_CASE("noise processes: one seed, one sequence - checkpoints continue mid-episode", "[noise]") {
    const auto starts = std::vector<std::vector<bool>>{
        {true, true, true}, {false, false, false}, {false, true, false}, {false, false, false}};
    auto as_tensor = [](const std::vector<bool>& v) {
        auto t = torch::zeros({static_cast<int64_t>(v.size())}, torch::kBool);
        for (size_t i = 0; i < v.size(); ++i) t[i] = static_cast<bool>(v[i]);
        return t;
    };
    for (const char* name : {"white", "ar1", "ou", "pink", "colored"}) {
        INFO(name);
        const auto o = NoiseOptions()
                           .noise(name)
                           .noise_beta(name == std::string("colored") ? 2.0 : 1.0)
                           .noise_chunk(5);
        auto a = noise_of(o, 3, 2, 42), b = noise_of(o, 3, 2, 42), other = noise_of(o, 3, 2, 43);
        bool differs = false;
        for (const auto& s : starts) {
            auto xa = a->sample(as_tensor(s)).clone();
            CHECK(torch::equal(xa, b->sample(as_tensor(s))));
            differs = differs || !torch::equal(xa, other->sample(as_tensor(s)));
        }
        CHECK(differs);
        // Mid-episode (and mid-chunk) save, load into a process of another seed, continue.
        acerac::TensorArchive out;
        a->save(out, "noise/");
        const auto in = acerac::TensorArchive::from_bytes(out.to_bytes(), "noise test");
        auto c = noise_of(o, 3, 2, 999);
        c->load(in, "noise/");
        CHECK(torch::equal(c->last(), a->last()));
        for (int t = 0; t < 12; ++t) {
            auto s = torch::tensor({t % 4 == 0, false, t == 7});
            CHECK(torch::equal(a->sample(s), c->sample(s)));
        }
    }
    // A checkpoint of another shape is refused with one clear line.
    auto small = noise_of(NoiseOptions().noise("ar1"), 2, 1, 0);
    small->sample(trues(2));
    acerac::TensorArchive out;
    small->save(out, "noise/");
    const auto in = acerac::TensorArchive::from_bytes(out.to_bytes(), "noise test");
    auto big = noise_of(NoiseOptions().noise("ar1"), 3, 1, 0);
    CHECK_THROWS_WITH(big->load(in, "noise/"), Catch::Contains("noise checkpoint: 'noise/xi'"));
}

TEST_CASE("make_noise: the names, pink is colored with beta 1, bad values give one line",
          "[noise]") {
    CHECK(noise_of(NoiseOptions().noise("white"), 1, 1, 0)->name() == "white");
    auto pink = noise_of(NoiseOptions().noise("pink"), 1, 1, 0, 0.01, 200);
    auto* colored = dynamic_cast<const ColoredNoise*>(pink.get());
    REQUIRE(colored != nullptr);
    CHECK(colored->beta() == 1.0);
    CHECK(colored->chunk() == 200);  // the episode length by default
    CHECK(pink->markov() == nullptr);
    CHECK_FALSE(acerac::is_markov_noise("pink"));
    CHECK(acerac::is_markov_noise("ou"));
    CHECK(noise_of(NoiseOptions().noise("ar1").noise_std(0.2).unit_std(true), 1, 1, 0)->sigma() ==
          1.0);
    using Catch::Contains;
    auto bad = [](const NoiseOptions& o, double dt = 0.01) { return noise_of(o, 1, 1, 0, dt); };
    CHECK_THROWS_WITH(
        bad(NoiseOptions().noise("brown")),
        Contains("--noise must be white, ar1, ou, pink, colored or gsde (got 'brown')"));
    CHECK_THROWS_WITH(bad(NoiseOptions().noise_std(-1)), Contains("--noise-std"));
    CHECK_THROWS_WITH(bad(NoiseOptions().noise_alpha(1.0)), Contains("--noise-alpha"));
    CHECK_THROWS_WITH(bad(NoiseOptions().noise_theta(0)), Contains("--noise-theta"));
    CHECK_THROWS_WITH(bad(NoiseOptions().noise_beta(std::nan(""))), Contains("--noise-beta"));
    CHECK_THROWS_WITH(bad(NoiseOptions().noise("pink").noise_beta(2)),
                      Contains("--noise-beta") && Contains("--noise colored"));
    CHECK_THROWS_WITH(bad(NoiseOptions().noise_reset("sometimes")), Contains("--noise-reset"));
    CHECK_THROWS_WITH(bad(NoiseOptions().noise_chunk(-1)), Contains("--noise-chunk"));
    CHECK_THROWS_WITH(bad(NoiseOptions().noise("ou"), 0.0), Contains("control dt"));
    CHECK_THROWS_AS(make_noise(NoiseOptions().noise("colored"), 1, 1, 0.01, 0, gen(0)),
                    std::invalid_argument);
}

TEST_CASE("white and ar1 draw what the agents drew before the component: sigma * randn, eq. (4)",
          "[noise]") {
    // The agents' defaults therefore give the same numbers as before (docs/noise.md).
    auto shared = gen(77), reference = gen(77);
    auto white = make_noise(NoiseOptions().noise("white").noise_std(0.3), 4, 3, 0.01, 100, shared);
    for (int t = 0; t < 3; ++t) {
        CHECK(torch::equal(white->sample(t == 1 ? trues(4) : falses(4)),
                           torch::randn({4, 3}, reference, torch::kFloat32) * 0.3));
    }
    // The process draws from the generator it was given, not a copy: the stream moved on.
    CHECK(torch::equal(torch::randn({2}, shared), torch::randn({2}, reference)));

    acerac::Ar1Noise ar1(4, 3, 0.5, 0.4, gen(5));
    auto g = gen(5);
    auto xi = torch::randn({4, 3}, g, torch::kFloat32) * 0.4;
    CHECK(torch::equal(ar1.sample(falses(4)), xi));
    auto restart = torch::tensor({false, true, false, false}).reshape({-1, 1});
    for (int t = 0; t < 3; ++t) {
        auto eps = torch::randn({4, 3}, g, torch::kFloat32) * 0.4;
        xi = torch::where(restart, eps, 0.5 * xi + std::sqrt(1.0 - 0.25) * eps);
        CHECK(torch::equal(ar1.sample(restart.reshape({-1})), xi));
    }
}
