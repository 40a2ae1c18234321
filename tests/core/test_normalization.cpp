// Observation and reward normalisation (acerac/core/agent/normalization.h): the running moments
// against a two-pass computation, the on-policy rollout storing what the policy saw, runs without
// normalisation keeping their checkpoints, and the reward scale under --time-scale.
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "acerac/core/agent/normalization.h"
#include "acerac/core/agent/on_policy.h"
#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/vec_env.h"
#include "tests/support/agent_harness.h"

namespace {

using acerac::NormalizationOptions;
using acerac::Normalizer;
using acerac::RunningMoments;

TEST_CASE("Running moments merged batch by batch equal a two-pass computation", "[normalization]") {
    torch::Generator gen = at::detail::createCPUGenerator(5);
    RunningMoments moments(3);
    CHECK(moments.count() == 0);
    CHECK(torch::equal(moments.variance(), torch::ones({3}, torch::kFloat64)));
    std::vector<torch::Tensor> seen;
    // Batches of 1 (zero spread alone), 0 (no change), and larger, far from the origin: the
    // naive sum-of-squares formula loses digits there, the merged M2 must not.
    for (int64_t n : {1, 0, 7, 2, 64, 1, 300}) {
        torch::Tensor batch =
            1e4 + torch::randn({n, 3}, gen, torch::kFloat64) * torch::tensor({1.0, 0.01, 50.0});
        moments.update(batch.to(torch::kFloat32));
        seen.push_back(batch.to(torch::kFloat32).to(torch::kFloat64));
    }
    const torch::Tensor all = torch::cat(seen);
    CHECK(moments.count() == all.size(0));
    CHECK(torch::allclose(moments.mean(), all.mean(0), 1e-13, 0.0));
    CHECK(torch::allclose(moments.variance(), all.var(0, false), 1e-9, 0.0));
}

TEST_CASE("Normalizer: off is the identity - clip bounds both parts", "[normalization]") {
    const torch::Tensor obs = torch::tensor({{1.0F, -2.0F}, {3.0F, 4.0F}});
    Normalizer off(NormalizationOptions(), 2, 2, 0.99);
    off.observe_obs(obs);
    off.observe_rewards(torch::tensor({1.0F, 2.0F}), torch::zeros({2}, torch::kBool));
    CHECK(off.obs_moments().count() == 0);
    CHECK(off.return_moments().count() == 0);
    CHECK(torch::equal(off.obs(obs), obs));

    Normalizer on(
        NormalizationOptions().normalize_obs(true).normalize_reward(true).normalize_clip(0.5), 2, 2,
        0.99);
    on.observe_obs(obs);
    CHECK(torch::equal(on.obs(obs).abs(), torch::full({2, 2}, 0.5F)));  // |z| = 1 before clip
    on.observe_rewards(torch::tensor({1.0F, 3.0F}), torch::zeros({2}, torch::kBool));
    CHECK(on.reward(torch::tensor({100.0F}))[0].item<float>() == 0.5F);
    CHECK_THROWS_WITH(NormalizationOptions().normalize_clip(0.0).validate(),
                      Catch::Contains("--normalize-clip"));
}

// An on-policy agent that records what it was given: the observations select_action() saw and
// the rollout it learned from.
struct RecordingOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION_GROUP(acerac::OnPolicyOptions, on_policy, acerac::OnPolicyOptions().horizon(40));
    ACERAC_OPTIONS_END;
};

class RecordingAgent : public acerac::OnPolicyAgent {
  public:
    RecordingAgent(const acerac::AgentContext& context, const RecordingOptions& options)
        : OnPolicyAgent(context, options.on_policy(), 0.9) {}
    std::vector<torch::Tensor> seen;
    torch::Tensor rollout_obs, rollout_next_obs, rollout_reward;

  private:
    torch::Tensor select_action(const torch::Tensor& obs, const torch::Tensor&,
                                acerac::ActMode mode) override {
        if (mode == acerac::ActMode::kExplore) seen.push_back(obs.clone());
        return torch::zeros({obs.size(0), act_dim()});
    }
    acerac::Metrics learn_from_rollout(const acerac::ReplayStorage& rollout) override {
        rollout_obs = rollout.field("obs").clone();
        rollout_next_obs = rollout.field("next_obs").clone();
        rollout_reward = rollout.field("reward").clone();
        return {};
    }
    void learner_state(acerac::StateArchive&) override {}
};

TEST_CASE("On-policy rollouts store the observations the policy saw and scaled rewards",
          "[normalization]") {
    RecordingOptions options;
    options.on_policy().normalization().normalize_obs(true).normalize_reward(true);
    auto env = acerac::testing::pendulum(2, 3);
    auto agent =
        acerac::make_agent<RecordingAgent>(acerac::testing::pendulum_context(2, 1), options);
    std::vector<torch::Tensor> raw_obs, raw_next, raw_reward, ended;
    torch::Tensor expected_reward = torch::zeros({20, 2}, torch::kFloat64);
    std::vector<double> returns, g(2, 0.0);
    for (int t = 0; t < 20; ++t) {
        raw_obs.push_back(env->obs().clone());
        const acerac::StepBatch& batch = env->step(
            agent->act(env->obs(), env->episode_start(), acerac::ActMode::kExplore).clone());
        raw_next.push_back(batch.next_obs.clone());
        for (int e = 0; e < 2; ++e) {
            g[e] = 0.9 * g[e] + batch.reward[e].item<double>();
            returns.push_back(g[e]);
        }
        // The step's rewards scale by the spread of every return so far, theirs included.
        const double sd =
            std::sqrt(torch::tensor(returns, torch::kFloat64).var(false).item<double>() + 1e-8);
        expected_reward[t] = batch.reward.to(torch::kFloat64) / sd;
        agent->observe(batch);
        if (agent->ready_to_update()) agent->update();
    }
    REQUIRE(agent->rollout_obs.defined());
    // The stored observations are exactly those select_action() received.
    CHECK(torch::equal(agent->rollout_obs, torch::stack(agent->seen)));
    // ... which are the raw ones normalised by the moments of every observation up to them.
    for (int t : {0, 5, 19}) {
        const torch::Tensor upto =
            torch::cat(std::vector<torch::Tensor>(raw_obs.begin(), raw_obs.begin() + t + 1))
                .to(torch::kFloat64);
        const torch::Tensor z =
            ((raw_obs[t].to(torch::kFloat64) - upto.mean(0)) / (upto.var(0, false) + 1e-8).sqrt())
                .clamp(-10.0, 10.0);
        INFO("step " << t);
        CHECK(torch::allclose(agent->rollout_obs[t].to(torch::kFloat64), z, 1e-5, 1e-5));
    }
    CHECK(torch::allclose(agent->rollout_reward.to(torch::kFloat64), expected_reward, 1e-5, 1e-6));
    CHECK_FALSE(torch::equal(agent->rollout_next_obs, torch::stack(raw_next)));
}

TEST_CASE("Without normalisation the checkpoint has no normalisation keys", "[normalization]") {
    RecordingOptions options;
    auto plain =
        acerac::make_agent<RecordingAgent>(acerac::testing::pendulum_context(2, 1), options);
    acerac::TensorArchive out;
    plain->save(out);
    for (const auto& key : out.keys()) CHECK(key.find("normalization") == std::string::npos);
    options.on_policy().normalization().normalize_obs(true);
    auto normalized =
        acerac::make_agent<RecordingAgent>(acerac::testing::pendulum_context(2, 1), options);
    acerac::TensorArchive with;
    normalized->save(with);
    bool found = false;
    for (const auto& key : with.keys()) found = found || key == "normalization/obs/mean";
    CHECK(found);
}

// A constant reward r per step of length 1 at discount γ, or r/K per step of length 1/K at γ^(1/K)
// (what --time-scale K does): the returns cover the same range, so their spread is about the
// same and a normalised reward is 1/K as large: per unit of time the task is scaled alike.
TEST_CASE("Reward normalisation keeps its meaning under --time-scale", "[normalization]") {
    auto spread = [](int k) {
        const double gamma = std::pow(0.99, 1.0 / k);
        Normalizer n(NormalizationOptions().normalize_reward(true), 1, 1, gamma);
        for (int t = 0; t < 1000 * k; ++t) {
            n.observe_rewards(torch::tensor({1.0F / static_cast<float>(k)}),
                              torch::tensor({t % (500 * k) == 500 * k - 1}));
        }
        return std::sqrt(n.return_moments().variance().item<double>());
    };
    const double one = spread(1), three = spread(3), ten = spread(10);
    CHECK(three / one == Approx(1.0).epsilon(0.02));
    CHECK(ten / one == Approx(1.0).epsilon(0.02));
}

}  // namespace
