// The plumbing every agent shares: the registry builds agents whose initial state depends on the
// seed alone; off-policy counters, the learning-starts gate, gradient steps per transition and
// the update cadence; metric averaging by name; every option declares its time meaning and old
// names do not clash.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/agent/learning_agent.h"
#include "acerac/core/agent/metrics.h"
#include "acerac/core/agent/off_policy.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/vec_env.h"
#include "tests/support/field_collector.h"

namespace {

acerac::AgentContext pendulum_context(int num_envs, uint64_t seed) {
    auto env = acerac::env_registry().make("Pendulum");
    return acerac::AgentContext{env->spec(), num_envs, seed, 1};
}

// The agent's state as values: for learning agents every parameter, tensor, generator state,
// counter, optimiser moment and buffer; for others the bytes of their checkpoint.
std::vector<torch::Tensor> state_of(acerac::Agent& agent) {
    if (auto* learning = dynamic_cast<acerac::LearningAgent*>(&agent)) {
        return learning->state_values();
    }
    acerac::TensorArchive out;
    agent.save(out);
    const std::string s = out.to_bytes();
    return {torch::from_blob(const_cast<char*>(s.data()), {static_cast<int64_t>(s.size())},
                             torch::kUInt8)
                .clone()};
}

bool same_state(acerac::Agent& a, acerac::Agent& b) {
    const auto x = state_of(a), y = state_of(b);
    if (x.size() != y.size()) return false;
    for (size_t i = 0; i < x.size(); ++i) {
        if (x[i].sizes() != y[i].sizes() || x[i].scalar_type() != y[i].scalar_type() ||
            !torch::equal(x[i], y[i])) {
            return false;
        }
    }
    return true;
}

using acerac::testing::FieldCollector;

}  // namespace

TEST_CASE("the registry knows the built-in algorithms and envs", "[registry]") {
    const auto algos = acerac::agent_registry().names();
    CHECK(std::is_sorted(algos.begin(), algos.end()));
    for (const char* name : {"random", "acerac"}) CHECK(acerac::agent_registry().contains(name));
    CHECK(acerac::env_registry().contains("Pendulum"));
    CHECK_THROWS_AS(acerac::agent_registry().get("nope"), acerac::UnknownName);
}

TEST_CASE("an agent's initial state depends on its seed alone", "[registry][seeding]") {
    for (const auto& name : acerac::agent_registry().names()) {
        INFO(name);
        auto make = [&](uint64_t seed, int global_draws) {
            torch::manual_seed(1000 + global_draws);  // whatever the caller did before
            torch::randn({global_draws + 1});
            auto factory = acerac::agent_registry().get(name).make_factory();
            return factory->make(pendulum_context(1, seed));
        };
        auto a = make(7, 0), b = make(7, 5), c = make(8, 0);
        CHECK_FALSE(state_of(*a).empty());
        CHECK(same_state(*a, *b));
        const torch::Tensor obs = torch::randn({4, 3});
        const torch::Tensor start = torch::zeros({4}, torch::kBool);
        {
            torch::NoGradGuard no_grad;
            CHECK(torch::equal(a->act(obs, start, acerac::ActMode::kDeterministic),
                               b->act(obs, start, acerac::ActMode::kDeterministic)));
        }
        CHECK_FALSE(same_state(*a, *c));  // another seed: so the check above can fail
        // Building the agent left the caller's global stream where it was.
        torch::manual_seed(99);
        const torch::Tensor expected = torch::randn({3});
        torch::manual_seed(99);
        auto d = acerac::agent_registry().get(name).make_factory()->make(pendulum_context(1, 3));
        CHECK(torch::equal(torch::randn({3}), expected));
    }
}

TEST_CASE("every option of every algorithm declares a time meaning - names are unique",
          "[registry][options]") {
    for (const auto& name : acerac::agent_registry().names()) {
        INFO(name);
        auto factory = acerac::agent_registry().get(name).make_factory();
        FieldCollector c;
        factory->visit(c);
        std::set<std::string> current, old;
        for (const auto& f : c.fields) {
            INFO(f.name);
            CHECK(current.insert(f.name).second);
            CHECK_FALSE(f.help.empty());
            for (const auto& o : f.old_names) CHECK(old.insert(o).second);
        }
        for (const auto& o : old) CHECK(current.count(o) == 0);  // an old name never means two
    }
}

namespace {

// A minimal off-policy agent that counts its gradient steps and records an acting-time extra.
struct CountingOptions {
    TORCH_ARG(acerac::OffPolicyOptions, off_policy) = acerac::OffPolicyOptions();

  public:
    template <typename F>
    void for_each_field(F&& f) {
        off_policy_.for_each_field(f);
    }
    void validate() const { off_policy_.validate(); }
};

class CountingAgent : public acerac::OffPolicyAgent {
  public:
    CountingAgent(const acerac::AgentContext& c, const CountingOptions& o)
        : OffPolicyAgent(c, o.off_policy(), 0.99, {{"stamp", {}, torch::kFloat32}}) {}
    torch::Tensor select_action(const torch::Tensor& obs, const torch::Tensor&,
                                acerac::ActMode) override {
        remember("stamp", torch::full({obs.size(0)}, static_cast<float>(env_steps())));
        return torch::zeros({obs.size(0), act_dim()});
    }
    int calls = 0;

  private:
    acerac::Metrics gradient_step() override {
        ++calls;
        acerac::Metrics m;
        m.add("train/call", calls);
        return m;
    }
    void learner_state(acerac::StateArchive& state) override {
        int64_t count = calls;
        state.counter("calls", count);
        calls = static_cast<int>(count);
    }
};

}  // namespace

TEST_CASE("off-policy base: learning starts at learning_starts transitions, N x gradient steps",
          "[off_policy]") {
    const int n = 3;
    CountingOptions o;
    o.off_policy().learning_starts(7).gradient_steps(2).buffer_size(10);
    auto agent = acerac::make_agent<CountingAgent>(pendulum_context(n, 1), o);
    auto env = acerac::make_vec_env("Pendulum", {}, n, 1);
    env->reset(0);
    // ceil(10 / 3) = 4 rows of 3 envs: at least buffer_size transitions.
    CHECK(agent->replay().capacity() == 4);
    std::vector<bool> ready;
    for (int t = 0; t < 4; ++t) {
        agent->observe(
            env->step(agent->act(env->obs(), env->episode_start(), acerac::ActMode::kExplore)));
        ready.push_back(agent->ready_to_update());
        if (agent->ready_to_update()) {
            const acerac::Metrics m = agent->update();
            CHECK(m.values.size() == 1);
        }
    }
    // 3, 6, 9, 12 transitions: the gate opens at 9 >= 7.
    CHECK(ready == std::vector<bool>{false, false, true, true});
    CHECK(agent->gradient_steps_done() == 2 * 2 * n);  // two updates of N x gradient_steps
    CHECK(agent->env_steps() == 12);
    // The acting-time extra went into the replay next to its transition.
    CHECK(agent->replay().field("stamp")[1][0].item<float>() == 3.0f);
    // observe() without the act() that remembers the extra is a logic error.
    CHECK_THROWS_AS(agent->observe(env->step(torch::zeros({n, 1}))), std::logic_error);
}

TEST_CASE("off-policy base: --train-every k updates after every k-th vector step, k x as long",
          "[off_policy][train_every]") {
    const int n = 2;
    CountingOptions o;
    o.off_policy().learning_starts(4).gradient_steps(1).train_every(3).buffer_size(40);
    auto agent = acerac::make_agent<CountingAgent>(pendulum_context(n, 1), o);
    auto env = acerac::make_vec_env("Pendulum", {}, n, 1);
    env->reset(0);
    std::vector<int64_t> updated_at;
    for (int t = 1; t <= 10; ++t) {
        agent->observe(
            env->step(agent->act(env->obs(), env->episode_start(), acerac::ActMode::kExplore)));
        if (agent->ready_to_update()) {
            updated_at.push_back(t);
            agent->update();
        }
    }
    // Vector steps 3, 6, 9 (transitions 6, 12, 18 >= 4), each 3 x 1 x 2 gradient steps: the
    // same 2 per vector step as train-every 1 once learning runs.
    CHECK(updated_at == std::vector<int64_t>{3, 6, 9});
    CHECK(agent->gradient_steps_done() == 3 * 3 * n);
}

TEST_CASE("metrics: the mean over steps by name, one read of named tensors", "[metrics]") {
    acerac::MetricsMean mean;
    for (double v : {1.0, 2.0, 6.0}) {
        acerac::TensorMetrics t;
        t.add("loss/a", torch::tensor(v));
        t.add("train/b", 2 * v);
        t.add("grad/c", torch::tensor(-v, torch::kFloat32));
        mean.add(t.read());
    }
    const acerac::Metrics m = mean.mean();
    REQUIRE(m.values.size() == 3);
    CHECK(m.values[0].first == "loss/a");
    CHECK(m.get("loss/a") == Approx(3.0));
    CHECK(m.get("train/b") == Approx(6.0));
    CHECK(m.get("grad/c") == Approx(-3.0));
    acerac::Metrics other;
    other.add("loss/x", 1);
    other.add("train/b", 1);
    other.add("grad/c", 1);
    CHECK_THROWS_AS(mean.add(other), std::logic_error);
}

TEST_CASE("gradient_norm is the L2 norm of all the gradients together", "[metrics]") {
    torch::nn::Linear a(3, 2), b(2, 1), unused(4, 4);
    const torch::Tensor x = torch::randn({5, 3});
    b->forward(a->forward(x)).pow(2).sum().backward();
    std::vector<torch::Tensor> params = a->parameters();
    for (const auto& p : b->parameters()) params.push_back(p);
    for (const auto& p : unused->parameters()) params.push_back(p);  // no gradient: counts 0
    double squares = 0;
    for (const auto& p : params) {
        if (!p.grad().defined()) continue;
        const torch::Tensor g = p.grad().to(torch::kFloat64).flatten();
        for (int64_t i = 0; i < g.numel(); ++i)
            squares += g[i].item<double>() * g[i].item<double>();
    }
    REQUIRE(squares > 0);
    const torch::Tensor norm = acerac::gradient_norm(params);
    CHECK(norm.dim() == 0);
    CHECK(norm.item<double>() == Approx(std::sqrt(squares)).epsilon(1e-6));
    a->weight.mutable_grad()[0][1] = std::nanf("");
    CHECK(std::isnan(acerac::gradient_norm(params).item<double>()));
}

TEST_CASE("every learning agent reports finite, positive gradient norms as grad/ metrics",
          "[registry][metrics]") {
    // The trainer's finite check reads every metric by name, so a non-finite gradient stops a
    // run as `non-finite grad/<network>_norm ... at step N` (docs/training.md#non-finite-numbers).
    for (const auto& name : acerac::agent_registry().names()) {
        INFO(name);
        auto agent =
            acerac::agent_registry().get(name).make_factory()->make(pendulum_context(1, 3));
        if (!dynamic_cast<acerac::LearningAgent*>(agent.get())) continue;
        auto env = acerac::make_vec_env("Pendulum", {}, 1, 1);
        env->reset(3);
        std::vector<acerac::Metrics> updates;
        for (int t = 0; t < 40000 && updates.size() < 3; ++t) {
            torch::Tensor a =
                agent->act(env->obs(), env->episode_start(), acerac::ActMode::kExplore);
            agent->observe(env->step(a.clone()));
            if (agent->ready_to_update()) updates.push_back(agent->update());
        }
        REQUIRE(updates.size() == 3);
        for (size_t u = 0; u < updates.size(); ++u) {
            int norms = 0;
            for (const auto& [metric, value] : updates[u].values) {
                if (metric.rfind("grad/", 0) != 0) continue;
                INFO(metric << " in update " << u);
                ++norms;
                CHECK(std::isfinite(value));
                // TD3's delayed actor reports its last step's norm: 0 before its first.
                if (u == updates.size() - 1) CHECK(value > 0);
                CHECK(metric.size() > 10);
                CHECK(metric.substr(metric.size() - 5) == "_norm");
            }
            CHECK(norms >= 1);
        }
    }
}
