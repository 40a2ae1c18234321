// The twin critics SAC and TD3 share (acerac/core/agent/twin_q.h): values against the MLP on
// concat(s, a) computed by hand, Polyak averaging against its formula, and checkpoints in the
// current layout and in TD3's older one (bare MLPs, no mlp. level).
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "acerac/core/agent/twin_q.h"
#include "acerac/core/archive/state_archive.h"

namespace {

acerac::NetworkOptions small_network() {
    acerac::NetworkOptions network;
    network.hidden({8, 8});
    return network;
}

std::vector<torch::Tensor> copies(const std::vector<torch::Tensor>& params) {
    std::vector<torch::Tensor> out;
    for (const auto& p : params) out.push_back(p.detach().clone());
    return out;
}

}  // namespace

TEST_CASE("twin critics: Q(s, a) is the MLP on concat(s, a), targets start as copies", "[twin_q]") {
    torch::manual_seed(3);
    acerac::TwinQ critics(3, 2, small_network());
    const torch::Tensor obs = torch::randn({5, 3}), action = torch::rand({5, 2}) * 2 - 1;
    const acerac::TwinValues q = critics.online(obs, action);
    const torch::Tensor by_hand =
        critics.q1_network()->mlp()->forward(torch::cat({obs, action}, 1)).squeeze(1);
    CHECK(q.q1.sizes() == torch::IntArrayRef{5});
    CHECK(torch::equal(q.q1, by_hand));
    CHECK_FALSE(torch::allclose(q.q1, q.q2));  // two independently drawn critics
    const acerac::TwinValues t = critics.target(obs, action);
    CHECK(torch::equal(t.q1, q.q1));
    CHECK(torch::equal(t.q2, q.q2));
    CHECK_FALSE(t.q1.requires_grad());
    CHECK(torch::equal(t.min(), torch::min(t.q1, t.q2)));
    CHECK(critics.parameters().size() == 2 * critics.q1_network()->parameters().size());
}

TEST_CASE("twin critics: soft_update moves the targets by tau toward the online critics",
          "[twin_q]") {
    torch::manual_seed(4);
    acerac::TwinQ critics(3, 1, small_network());
    {
        torch::NoGradGuard no_grad;
        for (auto& p : critics.parameters()) p.add_(1.0);
    }
    const auto online = copies(critics.q1_network()->parameters());
    const auto before = copies(critics.q1_target_network()->parameters());
    critics.soft_update(0.25);
    const auto after = critics.q1_target_network()->parameters();
    for (size_t i = 0; i < after.size(); ++i)
        CHECK(torch::allclose(after[i], before[i] + 0.25 * (online[i] - before[i])));
    critics.set_q1_requires_grad(false);
    for (const auto& p : critics.q1_network()->parameters()) CHECK_FALSE(p.requires_grad());
    critics.set_q1_requires_grad(true);
    for (const auto& p : critics.q1_network()->parameters()) CHECK(p.requires_grad());
}

TEST_CASE("twin critics: checkpoints round trip, and TD3's bare-MLP records still load",
          "[twin_q]") {
    torch::manual_seed(5);
    acerac::TwinQ saved(3, 2, small_network());
    acerac::TensorArchive current;
    auto writer = acerac::StateArchive::writer(current);
    saved.state(writer);
    CHECK(current.keys().front().find("/mlp.") != std::string::npos);

    // The older layout: each critic's MLP parameters right under q1/, q2/, ...
    acerac::TensorArchive bare;
    for (const std::string name : {"q1", "q2", "q1_target", "q2_target"}) {
        acerac::QNetwork& net = name == "q1"          ? saved.q1_network()
                                : name == "q2"        ? saved.q2_network()
                                : name == "q1_target" ? saved.q1_target_network()
                                                      : saved.q2_target_network();
        for (const auto& p : net->mlp()->named_parameters())
            bare.write(name + "/" + p.key(), p.value());
    }
    for (const acerac::TensorArchive* archive : {&current, &bare}) {
        acerac::TwinQ loaded(3, 2, small_network());
        auto reader = acerac::StateArchive::reader(*archive);
        loaded.state(reader, /*read_bare_mlp_keys=*/true);
        const torch::Tensor obs = torch::randn({4, 3}), action = torch::randn({4, 2});
        const auto a = saved.online(obs, action), b = loaded.online(obs, action);
        const auto at = saved.target(obs, action), bt = loaded.target(obs, action);
        CHECK(torch::equal(a.q1, b.q1));
        CHECK(torch::equal(a.q2, b.q2));
        CHECK(torch::equal(at.q1, bt.q1));
        CHECK(torch::equal(at.q2, bt.q2));
    }
    // Without the flag, the bare layout is refused rather than half loaded.
    acerac::TwinQ strict(3, 2, small_network());
    auto reader = acerac::StateArchive::reader(bare);
    CHECK_THROWS(strict.state(reader));
}
