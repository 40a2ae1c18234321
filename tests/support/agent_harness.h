// Shared checks for every agent's own tests: the training loop in miniature, checkpoint round
// trips, seeded determinism and learning Pendulum. Agents are built with make_agent, as the
// registry builds them (initial weights from the agent's seed).
#pragma once

#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/agent/off_policy.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/vec_env.h"
#include "acerac/core/run/trainer.h"

namespace acerac::testing {

inline std::unique_ptr<VecEnv> pendulum(int num_envs, uint64_t seed) {
    auto env = make_vec_env("Pendulum", {}, num_envs, 1);
    env->reset(seed);
    return env;
}

inline AgentContext pendulum_context(int num_envs, uint64_t seed) {
    auto env = env_registry().get("Pendulum").make({});
    return AgentContext{env->spec(), num_envs, seed};
}

// The StepBatch tensors belong to the VecEnv; keep copies to replay them into another agent.
inline StepBatch copy_batch(const StepBatch& b) {
    StepBatch c;
    c.obs = b.obs.clone();
    c.action = b.action.clone();
    c.reward = b.reward.clone();
    c.next_obs = b.next_obs.clone();
    c.terminated = b.terminated.clone();
    c.truncated = b.truncated.clone();
    c.episode_start = b.episode_start.clone();
    c.reward_terms = b.reward_terms.clone();
    c.episode_return = b.episode_return.clone();
    c.episode_length = b.episode_length.clone();
    return c;
}

// Every parameter of two networks bit-identical (torch::equal), e.g. after one- and two-thread
// updates.
inline bool same_parameters(const torch::nn::Module& a, const torch::nn::Module& b) {
    const auto p = a.parameters(), q = b.parameters();
    if (p.size() != q.size()) return false;
    for (size_t i = 0; i < p.size(); ++i)
        if (!torch::equal(p[i], q[i])) return false;
    return true;
}

// One iteration of Trainer::run's loop; returns the explored actions.
inline torch::Tensor loop_step(Agent& agent, VecEnv& env, Metrics* metrics = nullptr) {
    torch::Tensor a = agent.act(env.obs(), env.episode_start(), ActMode::kExplore).clone();
    agent.observe(env.step(a));
    if (agent.ready_to_update()) {
        Metrics m = agent.update();
        if (metrics) *metrics = m;
    }
    return a;
}

// An agent built with update_threads 1 and one with 2, driven through the same Pendulum steps
// (2 envs): every explored action and every update's metrics must agree bit for bit, over more
// than `min_updates` updates. Returns both, {one thread, two threads}, for the caller to compare
// their networks.
template <typename AgentT, typename Options>
std::pair<std::unique_ptr<AgentT>, std::unique_ptr<AgentT>> check_threads_identical(
    const Options& options, int steps = 120, int min_updates = 50) {
    AgentContext one = pendulum_context(2, 5), two = one;
    two.update_threads = 2;
    auto serial = make_agent<AgentT>(one, options), threaded = make_agent<AgentT>(two, options);
    auto env = pendulum(2, 3);
    int updates = 0;
    for (int t = 0; t < steps; ++t) {
        torch::Tensor obs = env->obs().clone(), start = env->episode_start().clone();
        torch::Tensor action = serial->act(obs, start, ActMode::kExplore).clone();
        REQUIRE(torch::equal(action, threaded->act(obs, start, ActMode::kExplore)));
        const StepBatch& batch = env->step(action);
        serial->observe(batch);
        threaded->observe(batch);
        REQUIRE(serial->ready_to_update() == threaded->ready_to_update());
        if (!serial->ready_to_update()) continue;
        Metrics m1 = serial->update(), m2 = threaded->update();
        ++updates;
        REQUIRE(m1.values.size() == m2.values.size());
        for (size_t i = 0; i < m1.values.size(); ++i) {
            INFO(m1.values[i].first);
            REQUIRE(m1.values[i] == m2.values[i]);
        }
    }
    REQUIRE(updates > min_updates);
    return {std::move(serial), std::move(threaded)};
}

// Serialises `from` and loads it into `to` through a byte stream, as a checkpoint file would.
inline void copy_through_archive(const Agent& from, Agent& to) {
    TensorArchive out;
    from.save(out);
    to.load(TensorArchive::from_bytes(out.to_bytes(), "round trip"));
}

// Trains an agent, copies it through a checkpoint into an agent built with another seed, then
// drives both with the same observations: every explored and deterministic action and every
// update must agree bit for bit.
template <typename AgentT, typename Options>
void check_round_trip(const Options& options, int warm_steps, int compare_steps) {
    auto env = pendulum(1, 11);
    auto agent_a = make_agent<AgentT>(pendulum_context(1, 1), options);
    AgentT& a = *agent_a;
    for (int t = 0; t < warm_steps; ++t) loop_step(a, *env);
    auto agent_b = make_agent<AgentT>(pendulum_context(1, 2), options);
    AgentT& b = *agent_b;
    {
        torch::NoGradGuard no_grad;
        auto probe = torch::randn({4, env->spec().obs_dim});
        auto start = torch::zeros({4}, torch::kBool);
        REQUIRE_FALSE(torch::equal(a.act(probe, start, ActMode::kDeterministic),
                                   b.act(probe, start, ActMode::kDeterministic)));
    }
    copy_through_archive(a, b);
    for (int t = 0; t < compare_steps; ++t) {
        torch::Tensor obs = env->obs().clone(), start = env->episode_start().clone();
        REQUIRE(torch::equal(a.act(obs, start, ActMode::kDeterministic),
                             b.act(obs, start, ActMode::kDeterministic)));
        torch::Tensor xa = a.act(obs, start, ActMode::kExplore).clone();
        torch::Tensor xb = b.act(obs, start, ActMode::kExplore).clone();
        REQUIRE(torch::equal(xa, xb));
        const StepBatch& batch = env->step(xa);
        a.observe(batch);
        b.observe(batch);
        REQUIRE(a.ready_to_update() == b.ready_to_update());
        if (a.ready_to_update()) {
            Metrics ma = a.update(), mb = b.update();
            REQUIRE(ma.values == mb.values);
        }
    }
}

// Two agents and two envs from the same seed give identical actions and metrics; a third agent
// with another seed differs (so the check can fail).
template <typename AgentT, typename Options>
void check_determinism(const Options& options, int steps, int num_envs = 2) {
    auto run = [&](uint64_t seed) {
        auto env = pendulum(num_envs, seed);
        auto made = make_agent<AgentT>(pendulum_context(num_envs, seed), options);
        AgentT& agent = *made;
        std::vector<torch::Tensor> actions;
        std::vector<Metrics> metrics;
        for (int t = 0; t < steps; t += num_envs) {
            Metrics m;
            actions.push_back(loop_step(agent, *env, &m));
            metrics.push_back(m);
        }
        return std::make_pair(actions, metrics);
    };
    auto [a1, m1] = run(5);
    auto [a2, m2] = run(5);
    auto [a3, m3] = run(6);
    REQUIRE(a1.size() == a2.size());
    bool any_update = false;
    for (size_t t = 0; t < a1.size(); ++t) {
        REQUIRE(torch::equal(a1[t], a2[t]));
        REQUIRE(m1[t].values == m2[t].values);
        any_update = any_update || !m1[t].empty();
    }
    REQUIRE(any_update);
    REQUIRE_FALSE(torch::equal(torch::stack(a1), torch::stack(a3)));
}

// One hand-made transition of a single env: random s and s', the given reward and flags; the
// action is whatever the agent explores on s (so acting-time records such as log-densities match).
struct HandStep {
    float reward = 0;
    bool terminated = false;
    bool truncated = false;
    bool episode_start = false;
};

inline StepBatch hand_step(Agent& agent, const HandStep& h, int obs_dim, torch::Generator& gen) {
    StepBatch b;
    b.obs = torch::randn({1, obs_dim}, gen);
    b.episode_start = torch::tensor({h.episode_start});
    b.action = agent.act(b.obs, b.episode_start, ActMode::kExplore).clone();
    b.reward = torch::tensor({h.reward});
    b.next_obs = torch::randn({1, obs_dim}, gen);
    b.terminated = torch::tensor({h.terminated});
    b.truncated = torch::tensor({h.truncated});
    b.reward_terms = torch::zeros({1, 0}, torch::kFloat64);
    b.episode_return = torch::zeros({1}, torch::kFloat64);
    b.episode_length = torch::zeros({1}, torch::kInt64);
    return b;
}

// Feeds the steps to the agent in order; returns the batches (obs, action, next_obs as stored).
inline std::vector<StepBatch> feed(Agent& agent, const std::vector<HandStep>& steps, int obs_dim,
                                   uint64_t seed = 0) {
    torch::Generator gen = at::detail::createCPUGenerator(seed);
    std::vector<StepBatch> out;
    for (const HandStep& h : steps) {
        out.push_back(hand_step(agent, h, obs_dim, gen));
        agent.observe(out.back());
    }
    return out;
}

// The per-agent truncation tests' replay: a one-env off-policy agent fed one terminated step
// (reward 1.5) then one truncated step (reward -0.5); returns those two stored rows, their flags
// checked apart (terminated as float 0/1, ready for a target).
inline TransitionBatch feed_terminated_then_truncated(OffPolicyAgent& agent, int obs_dim) {
    feed(agent, {{1.5f, true, false, true}, {-0.5f, false, true, false}}, obs_dim);
    const ReplayStorage& replay = agent.replay();
    CHECK(replay.field("terminated")[0][0].item<bool>());
    CHECK_FALSE(replay.field("truncated")[0][0].item<bool>());
    CHECK_FALSE(replay.field("terminated")[1][0].item<bool>());
    CHECK(replay.field("truncated")[1][0].item<bool>());
    return UniformSampler::transitions(
        replay, {torch::tensor({0, 1}, torch::kInt64), torch::zeros({2}, torch::kInt64)});
}

}  // namespace acerac::testing
