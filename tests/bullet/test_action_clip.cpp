// --clip-actions: the env steps, and charges its costs on, the action clipped to its bounds
// (docs/envs.md#action-clipping). Checked against the plain env stepped with the clipped action.
#include <algorithm>
#include <catch2/catch.hpp>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/env/env_registry.h"
#include "envs/bullet/register.h"

namespace {

struct Step {
    std::vector<float> obs;
    std::vector<double> terms;
    double reward = 0;
    bool ended = false;
};

Step step(acerac::Env& env, const std::vector<double>& action) {
    Step s;
    s.obs.resize(env.spec().obs_dim);
    s.terms.resize(env.spec().reward_terms.size());
    const acerac::StepOutcome out = env.step(action.data(), s.obs.data(), s.terms.data());
    s.reward = out.reward;
    s.ended = out.terminated || out.truncated;
    return s;
}

// A Bullet env as `EnvRegistry::make` builds it, with or without --clip-actions.
std::unique_ptr<acerac::Env> make(const std::string& name, bool clip_actions) {
    static acerac::EnvRegistry registry;
    if (!registry.contains(name)) acerac::envs::register_bullet_envs(registry);
    acerac::EnvOptions options;
    options.clip_actions = clip_actions;
    return registry.make(name, options);
}

int term_index(const acerac::Env& env, const std::string& name) {
    const auto& names = env.spec().reward_terms;
    return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
}

}  // namespace

TEST_CASE("clip-actions: the env sees and charges the clipped action, the raw one costs more",
          "[bullet][clip_actions]") {
    auto clipped = make("Hopper", true);
    auto plain = make("Hopper", false);  // stepped with the clipped action by hand
    auto raw = make("Hopper", false);    // stepped with the action beyond the bounds
    const std::vector<double> big{2.5, -3.0, 0.4};
    std::vector<double> by_hand(big.size());
    for (size_t j = 0; j < big.size(); ++j) by_hand[j] = std::clamp(big[j], -1.0, 1.0);

    std::vector<float> o1(clipped->spec().obs_dim), o2(o1.size()), o3(o1.size());
    clipped->reset(7, o1.data());
    plain->reset(7, o2.data());
    raw->reset(7, o3.data());
    const int electricity = term_index(*plain, "electricity_cost");
    REQUIRE(electricity < static_cast<int>(plain->spec().reward_terms.size()));
    int steps = 0;
    for (; steps < 30; ++steps) {
        const Step c = step(*clipped, big), p = step(*plain, by_hand), r = step(*raw, big);
        CHECK(c.obs == p.obs);
        CHECK(c.terms == p.terms);
        CHECK(c.reward == p.reward);
        // The physics clips the torque itself: the raw action moves the robot the same way...
        CHECK(r.obs == p.obs);
        // ...but its electricity and stall costs are those of |a| up to 3.
        CHECK(r.terms[electricity] < p.terms[electricity]);
        if (p.ended) break;
    }
    CHECK(steps >= 5);
}

TEST_CASE("clip-actions: actions inside the bounds step exactly as without it",
          "[bullet][clip_actions]") {
    auto clipped = make("Walker2D", true);
    auto plain = make("Walker2D", false);
    std::vector<float> o1(clipped->spec().obs_dim), o2(o1.size());
    clipped->reset(3, o1.data());
    plain->reset(3, o2.data());
    std::vector<double> a(clipped->spec().act_dim);
    for (int t = 0; t < 40; ++t) {
        for (size_t j = 0; j < a.size(); ++j)
            a[j] = ((t * 7 + static_cast<int>(j) * 3) % 21 - 10) / 10.0;
        const Step c = step(*clipped, a), p = step(*plain, a);
        REQUIRE(c.obs == p.obs);
        REQUIRE(c.reward == p.reward);
        if (p.ended) break;
    }
    // The saved state carries over: a copy loaded from it continues identically.
    std::string bytes;
    REQUIRE(clipped->save_state(bytes));
    auto copy = make("Walker2D", true);
    REQUIRE(copy->load_state(bytes));
    const std::vector<double> beyond(a.size(), 1.7);
    const Step c = step(*clipped, beyond), k = step(*copy, beyond);
    CHECK(c.obs == k.obs);
    CHECK(c.reward == k.reward);
}
