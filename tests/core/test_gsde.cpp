// gSDE's maths (acerac/core/noise/gsde.h) against independent computations: the per-state
// variance by explicit sums and by Monte Carlo over exploration matrices, the log-density and
// entropy of the Gaussian per state, smoothness within one draw, gradients, expln, checkpoints.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/noise/gsde.h"

namespace {

using acerac::GsdeSettings;
using acerac::StateDependentNoise;

torch::Generator generator(uint64_t seed) { return at::detail::createCPUGenerator(seed); }

// A gSDE with distinct σ_ij, so that a transposed or summed-wrong formula shows.
StateDependentNoise made(int64_t f, int64_t a, GsdeSettings settings = {}) {
    StateDependentNoise sde(f, a, settings);
    torch::NoGradGuard no_grad;
    sde.log_std().copy_(torch::linspace(-1.5, 0.5, f * a).reshape({f, a}));
    return sde;
}

TEST_CASE("gSDE per-state variance: explicit sums, and Monte Carlo over exploration matrices",
          "[gsde]") {
    StateDependentNoise sde = made(4, 3);
    torch::Generator gen = generator(1);
    const torch::Tensor z = torch::randn({2, 4}, gen);
    const torch::Tensor sigma = sde.std().detach();
    torch::Tensor explicit_var = torch::full({2, 3}, 1e-6);
    for (int b = 0; b < 2; ++b)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 4; ++i)
                explicit_var[b][j] +=
                    std::pow(z[b][i].item<double>(), 2) * std::pow(sigma[i][j].item<double>(), 2);
    CHECK(torch::allclose(sde.variance(z).detach(), explicit_var, 1e-5, 1e-7));

    // 20000 matrices, each applied to the first state: mean 0, variance as above (±5 %: the
    // estimate's relative sd is sqrt(2/20000) = 1 %).
    const torch::Tensor matrices = sde.draw(20000, gen);
    const torch::Tensor eps =
        StateDependentNoise::noise(z[0].unsqueeze(0).expand({20000, 4}), matrices).detach();
    const torch::Tensor mean = eps.mean(0), var = eps.var(0);
    for (int j = 0; j < 3; ++j) {
        INFO("action " << j);
        const double sd = std::sqrt(explicit_var[0][j].item<double>());
        CHECK(std::abs(mean[j].item<double>()) < 4.0 * sd / std::sqrt(20000.0));
        CHECK(var[j].item<double>() == Approx(explicit_var[0][j].item<double>()).epsilon(0.05));
    }
}

TEST_CASE("gSDE log-density and entropy are those of the Gaussian per state", "[gsde]") {
    StateDependentNoise sde = made(3, 2);
    torch::Generator gen = generator(2);
    const torch::Tensor z = torch::randn({5, 3}, gen), mu = torch::randn({5, 2}, gen);
    const torch::Tensor u = mu + torch::randn({5, 2}, gen);
    const torch::Tensor var = sde.variance(z).detach().to(torch::kFloat64);
    for (int b = 0; b < 5; ++b) {
        double lp = 0.0, h = 0.0;
        for (int j = 0; j < 2; ++j) {
            const double v = var[b][j].item<double>();
            const double d = u[b][j].item<double>() - mu[b][j].item<double>();
            lp += -0.5 * d * d / v - 0.5 * std::log(2.0 * M_PI * v);
            h += 0.5 * std::log(2.0 * M_PI * M_E * v);
        }
        INFO("state " << b);
        CHECK(sde.log_prob(u, mu, z)[b].item<double>() == Approx(lp).epsilon(1e-5));
        CHECK(sde.entropy(z)[b].item<double>() == Approx(h).epsilon(1e-5));
    }
}

TEST_CASE("gSDE noise: linear in the features within one draw, redrawn across draws", "[gsde]") {
    StateDependentNoise sde = made(4, 2);
    torch::Generator gen = generator(3);
    acerac::GsdeActing acting(1, 4);  // one env, a draw every 4 steps
    acting.before_step(sde, 0, false, gen);
    const torch::Tensor z1 = torch::randn({1, 4}, gen), z2 = torch::randn({1, 4}, gen);
    // Nearby states, nearby noise: the same θ, so ε(z1 + δ) − ε(z1) = ε(δ) (up to rounding).
    const torch::Tensor delta = 1e-3 * z2;
    CHECK(torch::allclose(acting.noise(z1 + delta) - acting.noise(z1), acting.noise(delta), 1e-4,
                          1e-6));
    const torch::Tensor first = acting.noise(z1).clone();
    for (int64_t step = 1; step < 4; ++step) {  // within the interval: the same matrices
        acting.before_step(sde, step, false, gen);
        CHECK(torch::equal(acting.noise(z1), first));
    }
    acting.before_step(sde, 4, false, gen);  // the next interval: drawn afresh
    const torch::Tensor second = acting.noise(z1).clone();
    CHECK_FALSE(torch::allclose(second, first));
    acting.before_step(sde, 5, true, gen);  // a period start (a rollout's first step) draws too
    CHECK_FALSE(torch::allclose(acting.noise(z1), second));

    // One matrix per env: row b uses matrix b.
    acerac::GsdeActing three(3, -1);
    three.before_step(sde, 0, false, gen);
    const torch::Tensor z = torch::randn({3, 4}, gen);
    const torch::Tensor rows = three.noise(z);
    for (int b = 0; b < 3; ++b)
        CHECK(torch::allclose(rows[b], torch::matmul(z[b], three.matrices()[b]), 1e-6, 1e-7));
    CHECK_THROWS_WITH(three.noise(torch::randn({2, 4})), Catch::Contains("2 states for 3"));
    three.before_step(sde, 7, false, gen);  // freq <= 0: only period starts draw
    CHECK(torch::equal(three.noise(z), rows));
}

TEST_CASE("gSDE gradients reach log sigma through the matrices - features only if learned",
          "[gsde]") {
    torch::Generator gen = generator(4);
    for (bool learn : {false, true}) {
        GsdeSettings s;
        s.learn_features = learn;
        StateDependentNoise sde = made(3, 2, s);
        const torch::Tensor theta = sde.draw(1, gen);
        torch::Tensor latent = torch::randn({4, 3}, gen).requires_grad_();
        StateDependentNoise::noise(sde.features(latent), theta).pow(2).sum().backward();
        REQUIRE(sde.log_std().grad().defined());
        CHECK(sde.log_std().grad().abs().sum().item<double>() > 0.0);
        CHECK(latent.grad().defined() == learn);
    }
    // d log p / d log σ by central finite differences.
    StateDependentNoise sde = made(2, 2);
    const torch::Tensor z = torch::randn({3, 2}, gen), mu = torch::randn({3, 2}, gen);
    const torch::Tensor u = mu + 0.3 * torch::randn({3, 2}, gen);
    sde.log_prob(u, mu, z).sum().backward();
    const torch::Tensor grad = sde.log_std().grad().clone();
    const double h = 1e-3;
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
            torch::NoGradGuard no_grad;
            sde.log_std()[i][j] += h;
            const double up = sde.log_prob(u, mu, z).sum().item<double>();
            sde.log_std()[i][j] -= 2 * h;
            const double down = sde.log_prob(u, mu, z).sum().item<double>();
            sde.log_std()[i][j] += h;
            CHECK(grad[i][j].item<double>() == Approx((up - down) / (2 * h)).epsilon(2e-2));
        }
}

TEST_CASE("gSDE expln: exp below 0, 1 + log1p above, continuous at 0", "[gsde]") {
    GsdeSettings s;
    s.expln = true;
    StateDependentNoise sde(1, 3, s);
    {
        torch::NoGradGuard no_grad;
        sde.log_std().copy_(torch::tensor({{-2.0F, 0.0F, 30.0F}}));
    }
    const torch::Tensor sigma = sde.std().detach();
    CHECK(sigma[0][0].item<double>() == Approx(std::exp(-2.0)));
    CHECK(sigma[0][1].item<double>() == Approx(1.0));
    CHECK(sigma[0][2].item<double>() == Approx(1.0 + std::log1p(30.0)));
}

TEST_CASE("gSDE acting matrices survive a checkpoint - a wrong shape is refused",
          "[gsde][checkpoint]") {
    StateDependentNoise sde = made(3, 2);
    torch::Generator gen = generator(5);
    acerac::GsdeActing a(2, 8), b(2, 8);
    a.before_step(sde, 0, false, gen);
    acerac::TensorArchive out;
    acerac::StateArchive writer = acerac::StateArchive::writer(out);
    a.state(writer, "gsde/", sde);
    const acerac::TensorArchive in = acerac::TensorArchive::from_bytes(out.to_bytes(), "test");
    acerac::StateArchive reader = acerac::StateArchive::reader(in);
    b.state(reader, "gsde/", sde);
    const torch::Tensor z = torch::randn({2, 3}, gen);
    CHECK(torch::equal(a.noise(z), b.noise(z)));
    b.before_step(sde, 3, false, gen);  // mid-interval after the load: no new draw
    CHECK(torch::equal(a.noise(z), b.noise(z)));
    acerac::GsdeActing wrong(3, 8);
    acerac::StateArchive reader2 = acerac::StateArchive::reader(in);
    CHECK_THROWS_WITH(wrong.state(reader2, "gsde/", sde), Catch::Contains("want [3, 3, 2]"));
}

}  // namespace
