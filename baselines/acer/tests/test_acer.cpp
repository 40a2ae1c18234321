// ACER: truncated weights, trajectories cut at episode ends and at the write cursor, the TD
// coefficient against hand computations, checkpoints, determinism and learning Pendulum.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "baselines/acer/acer.h"
#include "tests/learning/cli_training.h"
#include "tests/support/agent_harness.h"

namespace acer = acerac::acer;
using acerac::ReplayStorage;
using acerac::acer::AcerAgent;
using acerac::acer::AcerOptions;

namespace {

// A one-env storage whose rows end episodes where `ends` says ('t' terminated, 'x' truncated).
ReplayStorage storage_with_ends(int64_t capacity, const std::string& ends) {
    ReplayStorage s(capacity, 1,
                    {{"terminated", {}, torch::kBool}, {"truncated", {}, torch::kBool}});
    for (char c : ends) {
        s.add(
            {{"terminated", torch::tensor({c == 't'})}, {"truncated", torch::tensor({c == 'x'})}});
    }
    return s;
}

acer::Trajectories windows(const ReplayStorage& s, std::vector<int64_t> starts, int64_t m) {
    auto rows = torch::tensor(starts, torch::kInt64);
    return acer::trajectory_windows(s, rows, torch::zeros_like(rows), m);
}

// Pendulum settings, documented: the same changes as the ACERAC agent's Pendulum config
// (acerac/algorithm/configs/Pendulum.ini), so the two are compared on equal terms. 200-step
// episodes with rewards down to -16 per step need far larger step-sizes than the paper's 1e-5 for
// 3M-step Bullet runs, and 64-unit layers suffice for a 3-d observation (and keep the 256 x 11
// states per minibatch inside the CI budget). Reward scale 0.1 and bound penalty 0.1 as ACERAC's,
// both needed (CLI runs, seed 0, 20k steps): -137 with both; -1200 with the scale alone (the
// means left [-1, 1], mean |A| 3 to 4.5, and the first-step weights fell to ~0.1); -770 with the
// penalty alone (the critic lagged far behind, V still falling at -360 after 9k steps); this test
// went from -1230 to -1406 with neither.
// Everything else is the appendix's.
AcerOptions pendulum_options() {
    AcerOptions o;
    o.actor_lr(3e-4)
        .critic_lr(1e-3)
        .network(acerac::NetworkOptions().hidden({64, 64}))
        .reward_scale(0.1)
        .bound_penalty(0.1);
    return o;
}

}  // namespace

TEST_CASE("ACER truncates the cumulative density ratio at b", "[acer]") {
    // Row 0: ratios 1.5, 1.2, 0.5 (4th step padded): products 1.5, 1.8, 0.9.
    // Row 1: ratios 3, 0.5, 2: products 3, 1.5, 3 → min(·, 2) = 2, 1.5, 2. (Truncating each ratio
    // before multiplying would give 2, 1, 2: the products are truncated, not the factors.)
    // Row 2: an overflowing ratio still gives b.
    auto lr = torch::log(torch::tensor(
        {{1.5, 1.2, 0.5, 7.0}, {3.0, 0.5, 2.0, 1.0}, {1.0, 1.0, 1.0, 1.0}}, torch::kFloat64));
    lr[2][1] = 1000.0;
    auto mask = torch::tensor({{1.0, 1.0, 1.0, 0.0}, {1.0, 1.0, 1.0, 1.0}, {1.0, 1.0, 1.0, 1.0}},
                              torch::kFloat64);
    auto w = acer::truncated_weights(lr, mask, 2.0);
    auto expected = torch::tensor(
        {{1.5, 1.8, 0.9, 0.0}, {2.0, 1.5, 2.0, 2.0}, {1.0, 2.0, 2.0, 2.0}}, torch::kFloat64);
    CHECK(torch::allclose(w, expected, 1e-12, 1e-12));
}

TEST_CASE("ACER trajectories end after episode ends and before the write cursor", "[acer]") {
    // Rows 0..6; row 2 terminated, row 5 truncated; the cursor is at row 7.
    ReplayStorage s = storage_with_ends(10, "..t..x.");
    auto t = windows(s, {0, 3, 6, 1, 2, 4}, 5);
    auto len = t.length;
    CHECK(len[0].item<int64_t>() == 3);  // 0, 1, 2 | cut after the terminal step
    CHECK(len[1].item<int64_t>() == 3);  // 3, 4, 5 | cut after the truncated step
    CHECK(len[2].item<int64_t>() == 1);  // 6 | row 7 is not written yet
    CHECK(len[3].item<int64_t>() == 2);  // 1, 2
    CHECK(len[4].item<int64_t>() == 1);  // the terminal step alone
    CHECK(len[5].item<int64_t>() == 2);  // 4, 5
    CHECK(t.mask[0].sum().item<double>() == 3);
    CHECK(t.mask[0][3].item<double>() == 0);
    // max length caps too
    CHECK(windows(s, {0}, 2).length[0].item<int64_t>() == 2);

    // A full ring: capacity 5 after 7 rows holds t = 5, 6 in rows 0, 1 and t = 2, 3, 4 in rows
    // 2..4; the cursor (row 2) holds the oldest step, so a trajectory from row 3 wraps to rows
    // 4, 0, 1 and stops before row 2.
    ReplayStorage ring = storage_with_ends(5, ".......");
    auto w = windows(ring, {3}, 8);
    CHECK(w.length[0].item<int64_t>() == 4);
    CHECK(torch::equal(w.rows[0].narrow(0, 0, 4), torch::tensor({3, 4, 0, 1}, torch::kInt64)));
}

TEST_CASE("ACER TD coefficient matches a hand computation", "[acer]") {
    // gamma 0.9: td_i = r_i + 0.9 (1 - term_i) V(s_{i+1}) - V(s_i) = 1.4, 2.8, 1.0 (terminal);
    // d = 1.4 * 1 + 0.9 * 2.8 * 0.5 + 0.81 * 1.0 * 2 = 4.28. Row 1: the same with its last step
    // padded out (weight 0): 1.4 + 1.26 = 2.66.
    auto rewards = torch::tensor({{1.0, 2.0, 3.0}, {1.0, 2.0, 3.0}}, torch::kFloat64);
    auto values = torch::tensor({{0.5, 1.0, 2.0}, {0.5, 1.0, 2.0}}, torch::kFloat64);
    auto next_values = torch::tensor({{1.0, 2.0, 4.0}, {1.0, 2.0, 4.0}}, torch::kFloat64);
    auto term = torch::tensor({{0.0, 0.0, 1.0}, {0.0, 0.0, 1.0}}, torch::kFloat64);
    auto weights = torch::tensor({{1.0, 0.5, 2.0}, {1.0, 0.5, 0.0}}, torch::kFloat64);
    auto d = acer::td_coefficient(rewards, values, next_values, term, weights, 0.9);
    CHECK(d[0].item<double>() == Approx(4.28));
    CHECK(d[1].item<double>() == Approx(2.66));
}

TEST_CASE("ACER trajectory lengths are Geometric(1 - lambda) + 1", "[acer]") {
    auto gen = at::detail::createCPUGenerator(3);
    const int n = 20000;
    double sum = 0;
    int twos = 0, below = 0;
    for (int i = 0; i < n; ++i) {
        int64_t m = acer::sample_max_length(0.9, gen);
        sum += m;
        twos += m == 2;
        below += m < 2;
    }
    CHECK(below == 0);
    CHECK(sum / n == Approx(11.0).margin(0.3));           // 1 / (1 - 0.9) + 1; sd of mean 0.07
    CHECK(twos / double(n) == Approx(0.1).margin(0.01));  // P(Geometric = 1) = 1 - lambda
}

TEST_CASE("ACER bound penalty is a squared hinge outside [-1, 1]", "[acer]") {
    auto p = acer::bound_penalty(torch::tensor({{1.5, -0.2, -3.0}}));
    CHECK(p[0].item<double>() == Approx(0.25 + 0.0 + 4.0));
}

TEST_CASE("ACER options reject bad values naming the flag", "[acer]") {
    using Catch::Contains;
    CHECK_THROWS_WITH(AcerOptions().lambda(1.0).validate(), Contains("--lambda"));
    CHECK_THROWS_WITH(AcerOptions().b(0).validate(), Contains("--b "));
    CHECK_THROWS_WITH(AcerOptions().noise(acerac::NoiseOptions().noise_std(-0.3)).validate(),
                      Contains("--noise-std") && Contains("-0.3"));
    // Correlated noise is refused (docs/noise.md#acer), with the reason.
    for (const char* name : {"ar1", "ou", "pink", "colored"}) {
        CHECK_THROWS_WITH(AcerOptions().noise(acerac::NoiseOptions().noise(name)).validate(),
                          Contains("--noise must be white for ACER") && Contains(name));
    }
    CHECK_THROWS_WITH(AcerOptions().actor_lr(0).validate(), Contains("--actor-lr"));
    CHECK_THROWS_WITH(AcerOptions().reward_scale(0).validate(), Contains("--reward-scale"));
    CHECK_THROWS_WITH(AcerOptions().bound_penalty(-1).validate(), Contains("--bound-penalty"));
    CHECK_NOTHROW(AcerOptions().validate());
}

TEST_CASE("ACER save/load round trip gives identical actions and updates", "[acer][checkpoint]") {
    AcerOptions o = pendulum_options();
    o.off_policy().learning_starts(100).batch_size(32);
    acerac::testing::check_round_trip<AcerAgent>(o, 150, 60);
}

TEST_CASE("ACER with one seed gives identical first 1000 steps", "[acer][determinism]") {
    AcerOptions o = pendulum_options();
    o.off_policy().learning_starts(400).batch_size(32);
    acerac::testing::check_determinism<AcerAgent>(o, 1000);
}

// "Learns, then unlearns" is a transient excursion, not a lasting collapse. With configs/
// Pendulum.ini, 10 deterministic episodes every 2k steps, the last evaluation at 20k steps: seeds
// 0-2 end at -139, -181, -187. Seed 3 was at -125 at 16k, -756 at 20k and back at -134 at 22k
// (and -122..-188 up to 34k): within 2k steps the policy mean left the box (mean |A| 0.68 -> 1.1)
// and the first-step weights fell (0.54 -> 0.26), then the bound penalty and the critic pulled it
// back. An actor step-size of 1e-4 instead of 3e-4 learnt far slower (-896 against -563 at 10k,
// seed 3), so the config keeps 3e-4 and the check takes the median of three seeds.
TEST_CASE("ACER learns Pendulum (acerac train, median of 3 seeds)", "[acer][learning]") {
    acerac::testing::check_learns_pendulum("acer", 20000, 4000, -400);
}

TEST_CASE(
    "ACER on a hand-built replay: first-step weights are 1 on-policy - terminated rows stop "
    "the bootstrap, truncated rows bootstrap",
    "[acer][truncation]") {
    AcerOptions o = pendulum_options();
    o.gamma(0.9).reward_scale(1.0).b(2.0);
    o.off_policy().learning_starts(3).batch_size(3);
    auto agent = acerac::make_agent<AcerAgent>(acerac::testing::pendulum_context(1, 8), o);
    // Row 0 ends terminated, row 1 starts a new episode and ends truncated, row 2 is mid-episode.
    const auto b = acerac::testing::feed(
        *agent, {{1.0f, true, false, true}, {2.0f, false, true, true}, {3.0f, false, false, true}},
        3);
    // Trajectories of up to 2 steps from rows 0 and 1 stop after one step (each ends its episode).
    const auto traj = acer::trajectory_windows(agent->replay(), torch::tensor({0, 1}),
                                               torch::zeros({2}, torch::kInt64), 2);
    REQUIRE(traj.length[0].item<int64_t>() == 1);
    REQUIRE(traj.length[1].item<int64_t>() == 1);
    const auto t = agent->targets(traj);
    // The policy has not changed since acting: every first-step density ratio is 1.
    CHECK(t.weights[0][0].item<double>() == Approx(1.0).margin(1e-6));
    CHECK(t.weights[1][0].item<double>() == Approx(1.0).margin(1e-6));
    // d = w (r + gamma (1 - terminated) V(s') - V(s)): moving s' must leave a terminated row's d
    // alone (no bootstrap) and change a truncated row's (bootstrap through V(final obs)).
    torch::NoGradGuard no_grad;
    const double d_terminated = t.d[0].item<double>();
    const double d_truncated = t.d[1].item<double>();
    auto storage_obs = agent->replay().field("next_obs");
    storage_obs[0][0].add_(10.0);
    storage_obs[1][0].add_(10.0);
    const auto t2 = agent->targets(traj);
    CHECK(t2.d[0].item<double>() == d_terminated);
    CHECK(t2.d[1].item<double>() != Approx(d_truncated));
}

TEST_CASE("ACER update on two threads gives exactly the one-thread result", "[acer][threads]") {
    // With update_threads 2 the actor's and the critic's halves (the passes behind d, then each
    // loss with its backward and Adam step) run concurrently; nothing may depend on it.
    AcerOptions o = pendulum_options();
    o.off_policy().buffer_size(600).batch_size(64).learning_starts(50);
    const auto initial = acerac::make_agent<AcerAgent>(acerac::testing::pendulum_context(2, 5), o);
    auto [serial, threaded] = acerac::testing::check_threads_identical<AcerAgent>(o);
    CHECK(acerac::testing::same_parameters(*serial->actor(), *threaded->actor()));
    CHECK(acerac::testing::same_parameters(*serial->critic(), *threaded->critic()));
    // The updates did move the actor (the equality above is not that of two idle agents).
    CHECK_FALSE(acerac::testing::same_parameters(*serial->actor(), *initial->actor()));
}

TEST_CASE("ACER normalisation: statistics two-pass exact - frozen in evaluation - checkpointed",
          "[acer][normalization]") {
    AcerOptions o = pendulum_options();
    o.off_policy().learning_starts(400).batch_size(32).buffer_size(1000);
    o.off_policy().normalization().normalize_obs(true).normalize_reward(true);
    acerac::testing::check_normalization<AcerAgent>(o, o.gamma(), 250);
}
