// Smoothness metrics on hand-made signals with known answers.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "acerac/core/smoothness.h"

using acerac::action_smoothness;

namespace {
std::vector<float> ar1(double alpha, int steps, int dims, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<float> out(steps * dims);
    std::vector<double> xi(dims);
    for (auto& v : xi) v = n(rng);
    for (int t = 0; t < steps; ++t)
        for (int j = 0; j < dims; ++j) {
            if (t > 0) xi[j] = alpha * xi[j] + std::sqrt(1 - alpha * alpha) * n(rng);
            out[t * dims + j] = static_cast<float>(xi[j]);
        }
    return out;
}
}  // namespace

TEST_CASE("Constant actions are perfectly smooth", "[smoothness]") {
    std::vector<float> c(300 * 2, 0.37f);
    auto s = action_smoothness(c, 2, 0.0165, 5.0);
    CHECK(s.msd == 0.0);
    CHECK(s.hf_power_share == 0.0);
}

TEST_CASE("A pure sine sits entirely below or above the cutoff", "[smoothness]") {
    const int steps = 400;
    const double dt = 0.01;  // 100 Hz sampling, Nyquist 50 Hz
    std::vector<float> low(steps), high(steps);
    for (int t = 0; t < steps; ++t) {
        low[t] = static_cast<float>(std::sin(2 * M_PI * 2.0 * t * dt));    // 2 Hz
        high[t] = static_cast<float>(std::sin(2 * M_PI * 30.0 * t * dt));  // 30 Hz
    }
    CHECK(action_smoothness(low, 1, dt, 10.0).hf_power_share == Approx(0.0).margin(1e-6));
    CHECK(action_smoothness(high, 1, dt, 10.0).hf_power_share == Approx(1.0).margin(1e-6));
    // msd of a sine with amplitude 1: 2 (1 - cos(w dt)) * 1/2
    CHECK(action_smoothness(low, 1, dt, 10.0).msd ==
          Approx(1.0 - std::cos(2 * M_PI * 2.0 * dt)).epsilon(0.02));
}

TEST_CASE("AR(1) with larger alpha is smoother than white noise", "[smoothness]") {
    const double dt = 0.0165, cutoff = 5.0;  // Nyquist 30.3 Hz
    auto white = action_smoothness(ar1(0.0, 4000, 3, 1), 3, dt, cutoff);
    auto mid = action_smoothness(ar1(0.5, 4000, 3, 2), 3, dt, cutoff);
    auto smooth = action_smoothness(ar1(0.9, 4000, 3, 3), 3, dt, cutoff);
    // msd = 2 var (1 - alpha) for a unit-variance stationary AR(1).
    CHECK(white.msd == Approx(2.0).epsilon(0.08));
    CHECK(mid.msd == Approx(1.0).epsilon(0.08));
    CHECK(smooth.msd == Approx(0.2).epsilon(0.12));
    // White noise spreads power evenly: share above 5 Hz ≈ (30.3 - 5) / 30.3.
    CHECK(white.hf_power_share == Approx((0.5 / dt - cutoff) / (0.5 / dt)).epsilon(0.04));
    CHECK(mid.hf_power_share < white.hf_power_share);
    CHECK(smooth.hf_power_share < mid.hf_power_share);
}

TEST_CASE("SmoothnessAccumulator weights by length and is NaN when empty", "[smoothness]") {
    acerac::SmoothnessAccumulator acc;
    CHECK(std::isnan(acc.mean().msd));
    acc.add({1.0, 0.5}, 1.0);
    acc.add({4.0, 0.0}, 3.0);
    CHECK(acc.mean().msd == Approx(3.25));
    CHECK(acc.mean().hf_power_share == Approx(0.125));
}
