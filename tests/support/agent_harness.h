// Shared checks for every agent's own tests: the training loop in miniature, checkpoint round
// trips, seeded determinism and learning Pendulum. Agents are built with make_agent, as the
// registry builds them (initial weights from the agent's seed).
#pragma once

#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <memory>
#include <sstream>
#include <type_traits>
#include <utility>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/agent/learning_agent.h"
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

// What the normalisation statistics of an agent must be after it acted on `obs` (every training
// observation, [T, N, obs_dim]) and saw `reward` and `ended` ([T, N]): the mean and population
// variance of the observations by a two-pass computation, and those of every discounted return
// G_t = γ G_{t-1} + r_t (reset after an episode end) computed step by step.
inline void check_statistics(const Normalizer& normalizer, const torch::Tensor& obs,
                             const torch::Tensor& reward, const torch::Tensor& ended,
                             double gamma) {
    const torch::Tensor flat = obs.to(torch::kFloat64).reshape({-1, obs.size(-1)});
    REQUIRE(normalizer.obs_moments().count() == flat.size(0));
    CHECK(torch::allclose(normalizer.obs_moments().mean(), flat.mean(0), 1e-10, 1e-12));
    CHECK(torch::allclose(normalizer.obs_moments().variance(), flat.var(0, false), 1e-10, 1e-12));
    std::vector<double> returns;
    std::vector<double> g(static_cast<size_t>(reward.size(1)), 0.0);
    for (int64_t t = 0; t < reward.size(0); ++t) {
        for (int64_t e = 0; e < reward.size(1); ++e) {
            g[e] = gamma * g[e] + reward[t][e].item<double>();
            returns.push_back(g[e]);
            if (ended[t][e].item<bool>()) g[e] = 0.0;
        }
    }
    const torch::Tensor all = torch::tensor(returns, torch::kFloat64);
    REQUIRE(normalizer.return_moments().count() == all.numel());
    CHECK(normalizer.return_moments().mean().item<double>() ==
          Approx(all.mean().item<double>()).epsilon(1e-10));
    CHECK(normalizer.return_moments().variance().item<double>() ==
          Approx(all.var(false).item<double>()).epsilon(1e-10));
}

// An agent with --normalize-obs and --normalize-reward on (in `options`) driven through `steps`
// vector steps of two Pendulum envs (episode ends included): its statistics are those of
// check_statistics; the normalised values follow the formula with them; acting
// deterministically (evaluation) changes no state at all; a checkpoint carries the statistics;
// an off-policy replay keeps the raw values and serves them normalised with the current ones.
template <typename AgentT, typename Options>
void check_normalization(const Options& options, double gamma, int steps) {
    auto env = pendulum(2, 7);
    auto made = make_agent<AgentT>(pendulum_context(2, 3), options);
    AgentT& agent = *made;
    std::vector<torch::Tensor> obs, rewards, ended;
    for (int t = 0; t < steps; ++t) {
        obs.push_back(env->obs().clone());
        const StepBatch& batch =
            env->step(agent.act(env->obs(), env->episode_start(), ActMode::kExplore).clone());
        rewards.push_back(batch.reward.clone());
        ended.push_back(torch::logical_or(batch.terminated, batch.truncated));
        agent.observe(batch);
        if (agent.ready_to_update()) agent.update();
    }
    const torch::Tensor all_ended = torch::stack(ended);
    REQUIRE(all_ended.any().item<bool>());  // the returns were reset at least once
    const Normalizer& n = agent.normalizer();
    check_statistics(n, torch::stack(obs), torch::stack(rewards), all_ended, gamma);

    // The formula, from the two-pass statistics; a far outlier is clipped.
    const torch::Tensor flat = torch::stack(obs).to(torch::kFloat64).reshape({-1, obs[0].size(1)});
    torch::Tensor probe = torch::randn({5, flat.size(1)}, torch::kFloat32) * 3.0;
    probe[0][0] = 1e6;
    const double clip = 10.0;
    const torch::Tensor expected =
        ((probe.to(torch::kFloat64) - flat.mean(0)) / (flat.var(0, false) + 1e-8).sqrt())
            .clamp(-clip, clip);
    CHECK(torch::allclose(n.obs(probe).to(torch::kFloat64), expected, 1e-5, 1e-5));
    CHECK(n.obs(probe)[0][0].item<float>() == static_cast<float>(clip));
    const torch::Tensor r = torch::tensor({-3.0F, 0.5F});
    CHECK(torch::allclose(
        n.reward(r).to(torch::kFloat64),
        r.to(torch::kFloat64) / std::sqrt(n.return_moments().variance().item<double>() + 1e-8),
        1e-6, 1e-7));

    // Evaluation: deterministic actions change no state (statistics included).
    const std::vector<torch::Tensor> before = agent.state_values();
    for (int k = 0; k < 3; ++k)
        agent.act(probe, torch::zeros({5}, torch::kBool), ActMode::kDeterministic);
    const std::vector<torch::Tensor> after = agent.state_values();
    REQUIRE(before.size() == after.size());
    for (size_t i = 0; i < before.size(); ++i) REQUIRE(torch::equal(before[i], after[i]));

    // A checkpoint carries the statistics (and the running returns).
    auto other = make_agent<AgentT>(pendulum_context(2, 4), options);
    REQUIRE(other->normalizer().obs_moments().count() == 0);
    copy_through_archive(agent, *other);
    const Normalizer& m = other->normalizer();
    CHECK(m.obs_moments().count() == n.obs_moments().count());
    CHECK(torch::equal(m.obs_moments().mean(), n.obs_moments().mean()));
    CHECK(torch::equal(m.obs_moments().variance(), n.obs_moments().variance()));
    CHECK(torch::equal(m.return_moments().variance(), n.return_moments().variance()));
    CHECK(torch::equal(m.running_return(), n.running_return()));

    if constexpr (std::is_base_of_v<OffPolicyAgent, AgentT>) {
        // Raw in the replay, in order; normalised with the current statistics when read.
        const ReplayStorage& replay = agent.replay();
        REQUIRE(replay.size() == steps);
        CHECK(torch::equal(replay.field("obs").narrow(0, 0, steps), torch::stack(obs)));
        CHECK(torch::equal(replay.field("reward").narrow(0, 0, steps), torch::stack(rewards)));
        const ReplayIndex index{torch::tensor({0, 3, steps - 1}), torch::tensor({1, 0, 1})};
        CHECK(torch::equal(UniformSampler::gather(replay, "obs", index),
                           n.obs(replay.field("obs").index({index.row, index.env}))));
        CHECK(torch::equal(UniformSampler::gather(replay, "next_obs", index),
                           n.obs(replay.field("next_obs").index({index.row, index.env}))));
        CHECK(torch::equal(UniformSampler::gather(replay, "reward", index),
                           n.reward(replay.field("reward").index({index.row, index.env}))));
    }
}

}  // namespace acerac::testing
