// Window sampling against a brute-force reference that walks the episodes in time order.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <map>
#include <vector>

#include "acerac/algorithm/acerac_agent.h"
#include "acerac/algorithm/window_sampler.h"

namespace {

using acerac::ReplayStorage;
using acerac::algorithm::Windows;
using acerac::algorithm::WindowSampler;

enum class End { kNone, kTerminated, kTruncated };

// One env's stream of transitions in time order, as a VecEnv with SAME_STEP autoreset makes it.
struct Step {
    int64_t episode;
    bool start;
    End end;
};

// Episodes of the given lengths, ending alternately terminated / truncated (per env offset), the
// last one left running.
std::vector<Step> make_stream(const std::vector<int>& lengths, int64_t total, int env) {
    std::vector<Step> s;
    int64_t episode = 0;
    size_t li = 0;
    while (static_cast<int64_t>(s.size()) < total) {
        const int len = lengths[li++ % lengths.size()];
        for (int k = 0; k < len && static_cast<int64_t>(s.size()) < total; ++k) {
            End end = End::kNone;
            if (k == len - 1) end = (episode + env) % 2 == 0 ? End::kTerminated : End::kTruncated;
            s.push_back({episode * 10 + env, k == 0, end});
        }
        ++episode;
    }
    return s;
}

std::vector<acerac::ReplayField> fields() {
    return {{"obs", {1}, torch::kFloat32},      {"action", {1}, torch::kFloat32},
            {"mean", {1}, torch::kFloat32},     {"reward", {}, torch::kFloat32},
            {"next_obs", {1}, torch::kFloat32}, {"terminated", {}, torch::kBool},
            {"truncated", {}, torch::kBool},    {"episode_start", {}, torch::kBool}};
}

// Fills a storage with `total` rows from per-env streams; obs = time step t (identifies the row),
// next_obs = t + 0.5 at episode ends (a "true final observation"), t + 1 otherwise.
ReplayStorage fill(int64_t capacity, const std::vector<std::vector<Step>>& streams, int64_t total) {
    const int envs = static_cast<int>(streams.size());
    ReplayStorage storage(capacity, envs, fields());
    for (int64_t t = 0; t < total; ++t) {
        auto obs = torch::full({envs, 1}, static_cast<float>(t));
        auto next = torch::empty({envs, 1});
        auto term = torch::zeros({envs}, torch::kBool), trunc = torch::zeros({envs}, torch::kBool);
        auto start = torch::zeros({envs}, torch::kBool);
        for (int e = 0; e < envs; ++e) {
            const Step& s = streams[e][t];
            term[e] = s.end == End::kTerminated;
            trunc[e] = s.end == End::kTruncated;
            start[e] = s.start;
            next[e][0] = static_cast<float>(t) + (s.end == End::kNone ? 1.0f : 0.5f);
        }
        storage.add({{"obs", obs},
                     {"action", obs * 2},
                     {"mean", obs * 3},
                     {"reward", obs.squeeze(1)},
                     {"next_obs", next},
                     {"terminated", term},
                     {"truncated", trunc},
                     {"episode_start", start}});
    }
    return storage;
}

struct Expected {
    int64_t length;
    bool has_prev;
};

// Brute force in time, not ring, coordinates: time t is stored iff total-capacity <= t < total.
Expected reference(const std::vector<Step>& s, int64_t t, int64_t total, int64_t capacity,
                   int64_t window_length) {
    const int64_t first_stored = std::max<int64_t>(0, total - capacity);
    int64_t length = 1;
    while (length < window_length && t + length < total && s[t + length - 1].end == End::kNone)
        ++length;
    const bool has_prev = t - 1 >= first_stored && s[t - 1].episode == s[t].episode;
    return {length, has_prev};
}

void check_all_windows(int64_t capacity, int64_t total, int64_t window_length) {
    std::vector<std::vector<Step>> streams = {make_stream({5, 2, 1, 7}, total, 0),
                                              make_stream({3, 1, 4}, total, 1)};
    auto storage = fill(capacity, streams, total);
    const int64_t first_stored = std::max<int64_t>(0, total - capacity);
    std::vector<int64_t> rows, envs, times;
    for (int64_t t = first_stored; t < total; ++t)
        for (int e = 0; e < 2; ++e)
            rows.push_back(t % capacity), envs.push_back(e), times.push_back(t);
    Windows w =
        WindowSampler::windows_at(storage, torch::tensor(rows), torch::tensor(envs), window_length);
    auto obs = WindowSampler::gather(storage, "obs", w).squeeze(2);
    auto prev_obs = WindowSampler::gather_prev(storage, "obs", w).squeeze(1);
    for (size_t b = 0; b < rows.size(); ++b) {
        const int e = static_cast<int>(envs[b]);
        const int64_t t = times[b];
        const Expected x = reference(streams[e], t, total, capacity, window_length);
        INFO("capacity " << capacity << " total " << total << " window_length " << window_length
                         << " t " << t << " env " << e);
        REQUIRE(w.length[b].item<int64_t>() == x.length);
        REQUIRE(w.has_prev[b].item<bool>() == x.has_prev);
        REQUIRE(w.env[b].item<int64_t>() == e);
        for (int64_t k = 0; k < window_length; ++k) {
            CHECK(w.valid[b][k].item<bool>() == (k < x.length));
            if (k >= x.length) continue;
            // Position k is time t + k of the same env and the same episode.
            CHECK(obs[b][k].item<float>() == static_cast<float>(t + k));
            CHECK(streams[e][t + k].episode == streams[e][t].episode);
        }
        if (x.has_prev) CHECK(prev_obs[b].item<float>() == static_cast<float>(t - 1));
    }
}

}  // namespace

TEST_CASE("windows match a brute-force episode walk (not full, full, wrapped)", "[window]") {
    for (int64_t window_length : {1, 2, 4, 6}) {
        check_all_windows(/*capacity=*/50, /*total=*/23, window_length);  // not full yet
        check_all_windows(/*capacity=*/23, /*total=*/23, window_length);  // exactly full
        check_all_windows(/*capacity=*/7, /*total=*/31, window_length);   // wrapped several times
        check_all_windows(/*capacity=*/9, /*total=*/13, window_length);   // wrapped once
    }
}

TEST_CASE("windows are cut after ends - termination and truncation stay apart", "[window]") {
    // env 0: episode of 3 steps, terminated; then 3 steps, truncated; then running.
    std::vector<Step> s = {{0, true, End::kNone},        {0, false, End::kNone},
                           {0, false, End::kTerminated}, {1, true, End::kNone},
                           {1, false, End::kNone},       {1, false, End::kTruncated},
                           {2, true, End::kNone},        {2, false, End::kNone}};
    auto storage = fill(16, {s}, static_cast<int64_t>(s.size()));
    auto w = WindowSampler::windows_at(storage, torch::tensor({1, 4, 6, 2, 7}),
                                       torch::zeros({5}, torch::kInt64), 4);
    CHECK(w.length[0].item<int64_t>() == 2);  // t = 1, 2 (cut after the terminal step)
    CHECK(w.length[1].item<int64_t>() == 2);  // t = 4, 5 (cut after the truncated step)
    CHECK(w.length[2].item<int64_t>() == 2);  // t = 6, 7 (cut at the newest row)
    CHECK(w.length[3].item<int64_t>() == 1);  // starts on the terminal step itself
    CHECK(w.length[4].item<int64_t>() == 1);
    CHECK(w.has_prev[0].item<bool>());
    CHECK(w.has_prev[1].item<bool>());
    CHECK_FALSE(w.has_prev[2].item<bool>());  // t = 6 starts an episode: Ω0, μ = η = 0

    auto batch = acerac::algorithm::gather_window_batch(storage, w);
    // The terminal flag is 1 at the terminated step only; the truncated window keeps 0 (so V of
    // its true final observation t + 0.5 is bootstrapped).
    CHECK(batch.terminated[0][1].item<float>() == 1.0f);
    CHECK(batch.terminated[1][1].item<float>() == 0.0f);
    CHECK(batch.next_obs[1][1][0].item<float>() == 5.5f);
    CHECK(batch.next_obs[0][0][0].item<float>() == 2.0f);
    CHECK(batch.valid[0][2].item<float>() == 0.0f);
    CHECK(batch.has_prev[2].item<float>() == 0.0f);
}

TEST_CASE("the oldest stored row never gets a predecessor, even inside an episode", "[window]") {
    // One long episode; capacity 5 after 12 rows: the oldest row (t = 7) sits at ring row 2 and its
    // ring predecessor (row 1) holds t = 11, the newest step.
    std::vector<Step> s(12, {0, false, End::kNone});
    s[0].start = true;
    auto storage = fill(5, {s}, 12);
    auto w = WindowSampler::windows_at(storage, torch::tensor({2, 3, 1}),
                                       torch::zeros({3}, torch::kInt64), 4);
    CHECK_FALSE(w.has_prev[0].item<bool>());
    CHECK(w.has_prev[1].item<bool>());
    CHECK(w.length[0].item<int64_t>() == 4);  // t = 7..10, rows 2, 3, 4, 0 (across the ring end)
    CHECK(w.length[2].item<int64_t>() == 1);  // the newest row t = 11
    auto obs = WindowSampler::gather(storage, "obs", w).squeeze(2);
    CHECK(obs[0][3].item<float>() == 10.0f);
}

TEST_CASE("window starts are uniform over stored transitions", "[window]") {
    std::vector<Step> s(30, {0, false, End::kNone});
    auto storage = fill(7, {s, s}, 30);  // 14 stored transitions
    torch::Generator generator = at::detail::createCPUGenerator(123);
    std::map<std::pair<int64_t, int64_t>, int> counts;
    const int draws = 70000;
    Windows w = WindowSampler::sample(storage, draws, 4, generator);
    for (int b = 0; b < draws; ++b)
        ++counts[{w.rows[b][0].item<int64_t>(), w.env[b].item<int64_t>()}];
    REQUIRE(counts.size() == 14);
    // Each count is Binomial(70000, 1/14): mean 5000, sd ≈ 68.
    for (const auto& [key, c] : counts) CHECK(std::abs(c - 5000) < 350);
}

TEST_CASE("window sampler rejects starts that are not stored", "[window]") {
    std::vector<Step> s(3, {0, false, End::kNone});
    auto storage = fill(10, {s}, 3);
    CHECK_THROWS_AS(
        WindowSampler::windows_at(storage, torch::tensor({5}), torch::zeros({1}, torch::kInt64), 4),
        std::invalid_argument);
    CHECK_THROWS_AS(
        WindowSampler::windows_at(storage, torch::tensor({1}), torch::zeros({1}, torch::kInt64), 0),
        std::invalid_argument);
}
