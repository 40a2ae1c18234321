// Replay storage: ring layout per env column, wrap-around, save/load; uniform sampler coverage.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <set>

#include "acerac/core/agent/replay.h"

using acerac::ReplayStorage;

namespace {
ReplayStorage make(int64_t capacity, int envs) {
    return ReplayStorage(capacity, envs,
                         {{"obs", {2}, torch::kFloat32}, {"done", {}, torch::kBool}});
}
void add_step(ReplayStorage& r, int t, int envs) {
    auto obs = torch::zeros({envs, 2});
    for (int e = 0; e < envs; ++e) obs[e][0] = t, obs[e][1] = e;
    r.add({{"obs", obs}, {"done", torch::full({envs}, t % 3 == 0, torch::kBool)}});
}
}  // namespace

TEST_CASE("ReplayStorage keeps env columns and wraps around", "[replay]") {
    auto r = make(4, 2);
    for (int t = 0; t < 6; ++t) add_step(r, t, 2);
    CHECK(r.size() == 4);
    CHECK(r.cursor() == 2);
    CHECK(r.total_added() == 6);
    const auto& obs = r.field("obs");
    // rows 0,1 were overwritten by t = 4, 5; rows 2,3 hold t = 2, 3
    CHECK(obs[0][1][0].item<float>() == 4);
    CHECK(obs[1][0][0].item<float>() == 5);
    CHECK(obs[2][0][0].item<float>() == 2);
    CHECK(obs[3][1][1].item<float>() == 1);  // env column kept
    CHECK(r.field("done")[3][0].item<bool>());
    CHECK_THROWS_WITH(r.add({{"obs", torch::zeros({2, 2})}}), Catch::Contains("expected 2"));
    CHECK_THROWS_WITH(r.field("nope"), Catch::Contains("nope"));
}

TEST_CASE("ReplayStorage round-trips through an archive", "[replay]") {
    auto r = make(5, 3);
    for (int t = 0; t < 7; ++t) add_step(r, t, 3);
    acerac::TensorArchive out;
    r.save(out, "replay/");
    const std::string bytes = out.to_bytes();
    const auto in = acerac::TensorArchive::from_bytes(bytes, "replay test");
    auto q = make(5, 3);
    q.load(in, "replay/");
    CHECK(q.size() == r.size());
    CHECK(q.cursor() == r.cursor());
    CHECK(torch::equal(q.field("obs"), r.field("obs")));
    CHECK(torch::equal(q.field("done"), r.field("done")));
    auto wrong = make(6, 3);
    CHECK_THROWS_WITH(wrong.load(in, "replay/"), Catch::Contains("capacity"));
}

TEST_CASE("UniformSampler draws only filled transitions, all of them", "[replay]") {
    auto r = make(10, 2);
    for (int t = 0; t < 4; ++t) add_step(r, t, 2);
    torch::Generator generator = at::detail::createCPUGenerator(3);
    auto idx = acerac::UniformSampler::sample(r, 2000, generator);
    CHECK(idx.row.max().item<int64_t>() == 3);
    CHECK(idx.row.min().item<int64_t>() == 0);
    std::set<std::pair<int64_t, int64_t>> seen;
    for (int i = 0; i < 2000; ++i)
        seen.insert({idx.row[i].item<int64_t>(), idx.env[i].item<int64_t>()});
    CHECK(seen.size() == 8);
    auto obs = acerac::UniformSampler::gather(r, "obs", idx);
    CHECK(torch::equal(obs.select(1, 0), idx.row.to(torch::kFloat32)));
    CHECK(torch::equal(obs.select(1, 1), idx.env.to(torch::kFloat32)));
}
