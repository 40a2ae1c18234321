// Pendulum against steps computed by hand from Gymnasium Pendulum-v1's equations.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "envs/classic/pendulum.h"

using acerac::envs::Pendulum;

TEST_CASE("Pendulum matches hand-computed Pendulum-v1 steps", "[pendulum]") {
    Pendulum env;
    std::vector<float> obs(3);
    env.reset(0, obs.data());
    env.set_state(0.5, 0.2);
    // (action, expected reward, theta, theta_dot) from u clipped to ±2, semi-implicit Euler.
    struct Row {
        double u, reward, theta, theta_dot;
    };
    const Row rows[] = {{1.0, -0.255, 0.5354784576976577, 0.7095691539531523},
                        {3.0, -0.34108601708244163, 0.6050913872654603, 1.3922585913560523},
                        {-0.7, -0.5604639854633132, 0.6907857133370612, 1.713886521432018}};
    std::vector<double> terms(3);
    for (const Row& r : rows) {
        auto out = env.step(&r.u, obs.data(), terms.data());
        CHECK(out.reward == Approx(r.reward).epsilon(1e-12));
        CHECK(env.theta() == Approx(r.theta).epsilon(1e-12));
        CHECK(env.theta_dot() == Approx(r.theta_dot).epsilon(1e-12));
        CHECK(obs[0] == Approx(std::cos(r.theta)).epsilon(1e-6));
        CHECK(obs[1] == Approx(std::sin(r.theta)).epsilon(1e-6));
        CHECK(obs[2] == Approx(r.theta_dot).epsilon(1e-6));
        CHECK(terms[0] + terms[1] + terms[2] == Approx(out.reward).epsilon(1e-12));
        CHECK_FALSE(out.terminated);
        CHECK_FALSE(out.truncated);
    }
}

TEST_CASE("Pendulum clips speed at 8 and normalises the angle in the cost", "[pendulum]") {
    Pendulum env;
    std::vector<float> obs(3);
    env.reset(1, obs.data());
    env.set_state(3.0, 7.9);
    const double u = 2.0;
    auto out = env.step(&u, obs.data());
    CHECK(env.theta_dot() == 8.0);  // 8.3058... before the clip
    CHECK(out.reward == Approx(-15.245).epsilon(1e-12));
    CHECK(acerac::envs::normalize_angle(3.5) == Approx(-2.7831853071795862));
    CHECK(acerac::envs::normalize_angle(-3.5) == Approx(2.7831853071795862));
    CHECK(acerac::envs::normalize_angle(7.0) == Approx(0.7168146928204138));
}

TEST_CASE("Pendulum truncates at 200 steps, never terminates", "[pendulum][contract]") {
    Pendulum env;
    std::vector<float> obs(3);
    env.reset(3, obs.data());
    const double u = 0.0;
    for (int t = 1; t <= 200; ++t) {
        auto out = env.step(&u, obs.data());
        CHECK_FALSE(out.terminated);
        REQUIRE(out.truncated == (t == 200));
    }
}

TEST_CASE("Pendulum reset draws theta in [-pi, pi] and theta_dot in [-1, 1], seeded",
          "[pendulum]") {
    Pendulum a, b;
    std::vector<float> oa(3), ob(3);
    double min_th = 10, max_th = -10, min_v = 10, max_v = -10;
    for (uint64_t s = 0; s < 2000; ++s) {
        a.reset(s, oa.data());
        min_th = std::min(min_th, a.theta()), max_th = std::max(max_th, a.theta());
        min_v = std::min(min_v, a.theta_dot()), max_v = std::max(max_v, a.theta_dot());
    }
    CHECK(min_th >= -M_PI);
    CHECK(max_th <= M_PI);
    CHECK(min_th < -3.0);  // the whole range is covered
    CHECK(max_th > 3.0);
    CHECK(min_v >= -1.0);
    CHECK(max_v <= 1.0);
    CHECK(min_v < -0.95);
    CHECK(max_v > 0.95);
    a.reset(42, oa.data());
    b.reset(42, ob.data());
    CHECK(a.theta() == b.theta());
    CHECK(oa == ob);
    b.reset(43, ob.data());
    CHECK(a.theta() != b.theta());
    CHECK(Pendulum().spec().action_high[0] == 2.0);
}
