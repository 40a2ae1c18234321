// Saved states of the Bullet envs: a fresh env loading a state continues bit-identically (through
// contacts and episode ends), the contact caches are needed for that, bad bytes are rejected.
#include <catch2/catch.hpp>
#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bullet_test_util.h"

using bullet_test::make_env;

namespace {

using acerac::envs::bullet::LocomotionEnv;

// One step: observation, reward, terms, flags and, after an episode end, the reset observation.
struct StepRecord {
    std::vector<float> obs, reset_obs;
    std::vector<double> terms;
    double reward = 0;
    int flags = 0;  // terminated + 2 * truncated
};

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    // memcmp must not see the null data() of an empty vector (UBSan: nonnull argument).
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_bits(const StepRecord& a, const StepRecord& b) {
    return same_bits(a.obs, b.obs) && same_bits(a.reset_obs, b.reset_obs) &&
           same_bits(a.terms, b.terms) && std::memcmp(&a.reward, &b.reward, sizeof a.reward) == 0 &&
           a.flags == b.flags;
}

// What an env produced over some steps, reset after every episode end.
struct Trajectory {
    std::vector<StepRecord> steps;
    int episode_ends = 0;
    int contact_steps = 0;  // steps with a foot on the floor
};

// Uniform actions in [-1.2, 1.2] (a little beyond the bounds, clipped by the env), from `rng`.
std::vector<double> random_action(std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> u(-1.2, 1.2);
    std::vector<double> a(n);
    for (double& x : a) x = u(rng);
    return a;
}

Trajectory run(LocomotionEnv& env, std::mt19937_64& action_rng, int steps) {
    const acerac::EnvSpec& spec = env.spec();
    const int n_feet = spec.obs_dim - 8 - 2 * spec.act_dim;
    Trajectory t;
    for (int i = 0; i < steps; ++i) {
        StepRecord r;
        r.obs.resize(spec.obs_dim);
        r.terms.resize(spec.reward_terms.size());
        const std::vector<double> a = random_action(action_rng, spec.act_dim);
        const acerac::StepOutcome out = env.step(a.data(), r.obs.data(), r.terms.data());
        r.reward = out.reward;
        r.flags = int(out.terminated) + 2 * int(out.truncated);
        for (int f = 0; f < n_feet; ++f) {
            if (r.obs[8 + 2 * spec.act_dim + f] != 0.0f) {
                ++t.contact_steps;
                break;
            }
        }
        if (out.terminated || out.truncated) {
            ++t.episode_ends;
            r.reset_obs.resize(spec.obs_dim);
            env.reset(std::nullopt, r.reset_obs.data());  // continues the env's RNG
        }
        t.steps.push_back(std::move(r));
    }
    return t;
}

// First step at which `b` differs from `a` from step `offset` on (bit for bit); -1 if never.
int first_difference(const Trajectory& a, const Trajectory& b, size_t offset = 0) {
    for (size_t i = 0; i < b.steps.size(); ++i) {
        if (offset + i >= a.steps.size() || !same_bits(a.steps[offset + i], b.steps[i])) {
            return static_cast<int>(i);
        }
    }
    return -1;
}

struct Saved {
    std::string bytes;
    std::mt19937_64 action_rng;  // where the actions continue
};

// Env `name` from seed 7, `warmup` random steps, then saved.
Saved warm_up_and_save(LocomotionEnv& env, int warmup, bool with_contacts = true) {
    std::vector<float> obs(env.spec().obs_dim);
    env.reset(7, obs.data());
    Saved s;
    s.action_rng.seed(11);
    run(env, s.action_rng, warmup);
    const bool ok =
        with_contacts ? env.save_state(s.bytes) : env.save_state_without_contacts(s.bytes);
    REQUIRE(ok);
    return s;
}

const char* const kEnvs[] = {"Hopper", "Walker2D", "HalfCheetah", "Ant"};

}  // namespace

TEST_CASE("a loaded state continues bit-identically", "[bullet][state]") {
    for (const char* name : kEnvs) {
        // Mid-episode after 50 steps; and HalfCheetah (which never falls) just before its time
        // limit, so every env crosses at least one episode end in the 300 continued steps.
        for (const int warmup : {50, 930}) {
            DYNAMIC_SECTION(name << " after " << warmup << " steps") {
                auto a = make_env(name);
                Saved s = warm_up_and_save(*a, warmup);
                std::mt19937_64 rng_b = s.action_rng;
                const int elapsed = a->elapsed_steps();
                const Trajectory ta = run(*a, s.action_rng, 300);
                CHECK(ta.contact_steps > 0);
                if (warmup == 930) CHECK(ta.episode_ends >= 1);

                auto b = make_env(name);
                REQUIRE(b->load_state(s.bytes));
                CHECK(b->elapsed_steps() == elapsed);
                std::string again;
                REQUIRE(b->save_state(again));
                CHECK(again == s.bytes);  // loading reproduces the saved world exactly
                const Trajectory tb = run(*b, rng_b, 300);
                CHECK(first_difference(ta, tb) == -1);
            }
        }
    }
}

TEST_CASE("a state of a time-scaled env continues bit-identically", "[bullet][state]") {
    auto a = make_env("Walker2D", 3);
    std::vector<float> obs(a->spec().obs_dim);
    a->reset(3, obs.data());
    std::mt19937_64 rng(2);
    run(*a, rng, 120);
    std::string bytes;
    REQUIRE(a->save_state(bytes));
    std::mt19937_64 rng_b = rng;
    const Trajectory ta = run(*a, rng, 300);
    auto b = make_env("Walker2D", 3);
    REQUIRE(b->load_state(bytes));
    CHECK(first_difference(ta, run(*b, rng_b, 300)) == -1);
}

TEST_CASE("a state loads into a used env of the same kind", "[bullet][state]") {
    for (const char* name : kEnvs) {
        SECTION(name) {
            auto a = make_env(name);
            Saved s = warm_up_and_save(*a, 40);
            std::mt19937_64 rng_b = s.action_rng;
            const Trajectory ta = run(*a, s.action_rng, 200);

            auto b = make_env(name);  // a different history: other seed, steps, contacts
            std::vector<float> obs(b->spec().obs_dim);
            b->reset(123, obs.data());
            std::mt19937_64 other(5);
            run(*b, other, 77);
            REQUIRE(b->load_state(s.bytes));
            const Trajectory tb = run(*b, rng_b, 200);
            CHECK(first_difference(ta, tb) == -1);
        }
    }
}

TEST_CASE("the solver's contact caches are needed for exact continuation", "[bullet][state]") {
    // Saved at each of 150 steps of a Hopper run and continued for 20 steps, compared with the
    // uninterrupted run: the full state always continues exactly; the same state without the
    // contact manifolds (bodies, joints, RNG, counters all restored, manifolds left empty) does
    // not always: a persistent contact point that the next collision pass does not recreate
    // changes the solver's rows. It matters rarely, as Bullet 3.24 does not warm-start
    // multibody contacts (see envs/bullet/README.md).
    constexpr int kSteps = 150, kAhead = 20;
    std::vector<float> obs(make_env("Hopper")->spec().obs_dim);
    auto reference = make_env("Hopper");
    reference->reset(7, obs.data());
    std::mt19937_64 reference_rng(11);
    const Trajectory uninterrupted = run(*reference, reference_rng, kSteps + kAhead);

    auto a = make_env("Hopper");
    a->reset(7, obs.data());
    std::mt19937_64 rng(11);
    int full_differs = 0, without_contacts_differs = 0;
    for (int t = 1; t <= kSteps; ++t) {
        run(*a, rng, 1);
        std::string full, without;
        REQUIRE(a->save_state(full));
        REQUIRE(a->save_state_without_contacts(without));
        auto b = make_env("Hopper"), c = make_env("Hopper");
        REQUIRE(b->load_state(full));
        REQUIRE(c->load_state(without));
        std::mt19937_64 rng_b = rng, rng_c = rng;
        if (first_difference(uninterrupted, run(*b, rng_b, kAhead), t) >= 0) ++full_differs;
        if (first_difference(uninterrupted, run(*c, rng_c, kAhead), t) >= 0) {
            ++without_contacts_differs;
        }
    }
    INFO(without_contacts_differs << " of " << kSteps
                                  << " restores without contacts diverged within 20 steps");
    CHECK(full_differs == 0);
    CHECK(without_contacts_differs >= 1);
}

TEST_CASE("states of other envs and malformed states are rejected", "[bullet][state]") {
    auto hopper = make_env("Hopper");
    const Saved s = warm_up_and_save(*hopper, 30);

    SECTION("another env") {
        auto walker = make_env("Walker2D");
        CHECK_THROWS_WITH(walker->load_state(s.bytes), Catch::Contains("\"Hopper\""));
    }
    SECTION("another time scale") {
        auto fine = make_env("Hopper", 2);
        CHECK_THROWS_WITH(fine->load_state(s.bytes), Catch::Contains("time scale"));
    }
    SECTION("truncated") {
        auto b = make_env("Hopper");
        const size_t n = s.bytes.size();
        for (size_t cut :
             {size_t(4), size_t(9), size_t(30), size_t(64), n / 3, n / 2, n - 100, n - 9, n - 1}) {
            INFO("cut to " << cut << " of " << n << " bytes");
            CHECK_THROWS_AS(b->load_state(s.bytes.substr(0, cut)), std::runtime_error);
        }
        CHECK_THROWS_WITH(b->load_state(s.bytes + "x"), Catch::Contains("extra bytes"));
    }
    SECTION("corrupt") {
        auto b = make_env("Hopper");
        std::string bad = s.bytes;
        bad[10] ^= 0x20;  // inside the magic (after the step counter and its length)
        CHECK_THROWS_WITH(b->load_state(bad), Catch::Contains("not a Bullet locomotion"));
    }
    SECTION("corrupt bytes anywhere never crash") {
        auto b = make_env("Hopper");
        std::mt19937_64 pick(1);
        for (int i = 0; i < 300; ++i) {
            std::string bad = s.bytes;
            bad[pick() % bad.size()] ^= static_cast<char>(1 + pick() % 255);
            try {
                b->load_state(bad);  // a flipped number in the physics may load; that is all
            } catch (const std::runtime_error&) {
            }
        }
        REQUIRE(b->load_state(s.bytes));
    }
    SECTION("a failed load leaves the env usable") {
        auto b = make_env("Hopper");
        CHECK_THROWS(b->load_state(s.bytes.substr(0, s.bytes.size() / 2)));
        REQUIRE(b->load_state(s.bytes));
    }
}
