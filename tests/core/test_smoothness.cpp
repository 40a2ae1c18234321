// Smoothness metrics on hand-made signals with known answers.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "acerac/core/run/smoothness.h"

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

TEST_CASE("Mean frequency of a sine on a DFT bin is its frequency", "[smoothness][mean_freq]") {
    const int steps = 400;
    const double dt = 0.01;  // bins every 1 / (400 * 0.01) = 0.25 Hz, Nyquist 50 Hz
    for (double f : {0.25, 2.0, 13.5, 30.0}) {
        std::vector<float> x(steps);
        for (int t = 0; t < steps; ++t)
            x[t] = static_cast<float>(0.7 * std::sin(2 * M_PI * f * t * dt + 0.3));
        INFO("f = " << f);
        CHECK(action_smoothness(x, 1, dt, 5.0).mean_freq_hz == Approx(f).epsilon(1e-4));
    }
    std::vector<float> c(steps * 2, -0.4f);
    CHECK(action_smoothness(c, 2, dt, 5.0).mean_freq_hz == 0.0);
}

TEST_CASE("Mean frequency weighs by amplitude, not power, and pools dimensions by amplitude",
          "[smoothness][mean_freq]") {
    const int steps = 400;
    const double dt = 0.01;
    auto sine = [&](double amplitude, double f, int t) {
        return amplitude * std::cos(2 * M_PI * f * t * dt);
    };
    // One dimension, two sines: amplitude 1 at 2 Hz and 0.25 at 20 Hz. Amplitude weights give
    // (1 * 2 + 0.25 * 20) / 1.25 = 5.6 Hz (power weights would give 3.06 Hz).
    std::vector<float> two(steps);
    for (int t = 0; t < steps; ++t) two[t] = static_cast<float>(sine(1, 2, t) + sine(0.25, 20, t));
    CHECK(action_smoothness(two, 1, dt, 5.0).mean_freq_hz == Approx(5.6).epsilon(1e-4));
    // Two dimensions: amplitude 1 at 2 Hz and 0.5 at 10 Hz. Pooled: (1 * 2 + 0.5 * 10) / 1.5;
    // the plain mean of the two dimensions' frequencies would be 6 Hz.
    std::vector<float> dims(steps * 2);
    for (int t = 0; t < steps; ++t) {
        dims[t * 2] = static_cast<float>(sine(1, 2, t));
        dims[t * 2 + 1] = static_cast<float>(sine(0.5, 10, t));
    }
    CHECK(action_smoothness(dims, 2, dt, 5.0).mean_freq_hz == Approx(7.0 / 1.5).epsilon(1e-4));
}

TEST_CASE("Mean frequency of white noise is the mean of the spectrum's frequencies - AR(1) less",
          "[smoothness][mean_freq]") {
    const int steps = 4000;
    const double dt = 0.0165;
    // Every bin's amplitude has the same distribution: the mean of f_k = k / (T dt), k = 1..T/2.
    const int k_max = steps / 2;
    const double uniform_mean = (k_max + 1) / 2.0 / (steps * dt);
    auto white = action_smoothness(ar1(0.0, steps, 3, 11), 3, dt, 5.0);
    auto mid = action_smoothness(ar1(0.5, steps, 3, 12), 3, dt, 5.0);
    auto smooth = action_smoothness(ar1(0.9, steps, 3, 13), 3, dt, 5.0);
    CHECK(white.mean_freq_hz == Approx(uniform_mean).epsilon(0.03));
    CHECK(mid.mean_freq_hz < white.mean_freq_hz);
    CHECK(smooth.mean_freq_hz < mid.mean_freq_hz);
}

TEST_CASE("msd of a stationary AR(1) is 2 sigma^2 (1 - alpha) (Monte Carlo over episodes)",
          "[smoothness]") {
    const double sigma = 0.3;
    for (double alpha : {0.0, 0.8, 0.97}) {
        acerac::SmoothnessAccumulator acc;
        for (int ep = 0; ep < 200; ++ep) {
            std::vector<float> x = ar1(alpha, 500, 2, 1000 + ep);
            for (float& v : x) v = static_cast<float>(sigma * v);
            acc.add(action_smoothness(x, 2, 0.0165, 5.0), 500);
        }
        INFO("alpha = " << alpha);
        CHECK(acc.mean().msd == Approx(2 * sigma * sigma * (1 - alpha)).epsilon(0.03));
    }
}

TEST_CASE("SmoothnessAccumulator raw sums round trip - three sums of old checkpoints load",
          "[smoothness]") {
    acerac::SmoothnessAccumulator acc;
    acc.add({1.0, 0.5, 4.0}, 2.0);
    acerac::SmoothnessAccumulator copy;
    copy.set_raw(acc.raw());
    CHECK(copy.mean().msd == 1.0);
    CHECK(copy.mean().mean_freq_hz == 4.0);
    acerac::SmoothnessAccumulator old;
    old.set_raw({2.0, 1.0, 2.0});  // msd, hf share, weight: no mean frequency
    CHECK(old.mean().msd == 1.0);
    CHECK(old.mean().hf_power_share == 0.5);
    CHECK(std::isnan(old.mean().mean_freq_hz));  // unknown until cleared
    old.clear();
    old.add({1.0, 0.0, 3.0}, 1.0);
    CHECK(old.mean().mean_freq_hz == 3.0);
    CHECK_THROWS_AS(old.set_raw({1.0, 2.0}), std::invalid_argument);
}
