// Non-finite numbers (docs/training.md#non-finite-numbers), by injection through the real
// training loop: a test env registered here returns NaN or an infinity at a chosen step, a spy
// agent records what it observes and reports a NaN loss or breaks its network at a chosen update.
// The run stops with the env, the step and the field (or the metric), nothing non-finite reaches
// the agent, and the last checkpoint written before stays as it was.
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>

#include "acerac/core/agent/agent.h"
#include "acerac/core/archive/checkpoint_file.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/base/run_failure.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/trainer.h"
#include "robust_test_util.h"

namespace {

using acerac::RunFailure;

// What the test env injects, and when: at the `at`-th step of the env whose first seed is odd
// (train env 1 of a run seeded 0; the evaluation env's seeds are even at step 0).
enum class Inject { kNone, kNanReward, kInfObs, kNanResetObs };
Inject g_inject = Inject::kNone;
int g_at = 0;

// Episodes of 10 steps (truncated); observation [t, 0.5], reward 1.
class InjectingEnv : public acerac::Env {
  public:
    InjectingEnv() {
        spec_.name = "NonFiniteTest";
        spec_.obs_dim = 2;
        spec_.act_dim = 1;
        spec_.action_low = {-1};
        spec_.action_high = {1};
        spec_.max_episode_steps = 10;
        spec_.control_dt = 0.1;
    }
    const acerac::EnvSpec& spec() const override { return spec_; }

  protected:
    void do_reset(std::optional<uint64_t> seed, float* obs) override {
        if (seed) odd_ = *seed % 2 == 1;
        ++resets_;
        t_ = 0;
        obs[0] = 0;
        obs[1] = 0.5f;
        // The third reset (after two episodes of 10 steps) starts from a NaN.
        if (odd_ && g_inject == Inject::kNanResetObs && resets_ == 3) obs[0] = std::nanf("");
    }
    acerac::StepOutcome do_step(const double*, float* obs, double*) override {
        ++steps_;
        obs[0] = static_cast<float>(++t_);
        obs[1] = 0.5f;
        double reward = 1;
        if (odd_ && steps_ == g_at && g_inject == Inject::kNanReward) reward = std::nan("");
        if (odd_ && steps_ == g_at && g_inject == Inject::kInfObs)
            obs[1] = std::numeric_limits<float>::infinity();
        return {reward, false, false};
    }
    bool do_save_state(std::string& bytes) const override {
        const int64_t v[] = {t_, steps_, resets_, odd_ ? 1 : 0};
        bytes.append(reinterpret_cast<const char*>(v), sizeof v);
        return true;
    }
    bool do_load_state(const std::string& bytes) override {
        int64_t v[4];
        if (bytes.size() != sizeof v) return false;
        std::memcpy(v, bytes.data(), sizeof v);
        t_ = v[0], steps_ = v[1], resets_ = v[2], odd_ = v[3] != 0;
        return true;
    }

  private:
    acerac::EnvSpec spec_;
    int64_t t_ = 0, steps_ = 0, resets_ = 0;
    bool odd_ = false;
};

ACERAC_REGISTER_ENV((acerac::EnvEntry{
    "NonFiniteTest", {}, "test only: injects non-finite numbers", [](const acerac::EnvOptions&) {
        return std::make_unique<InjectingEnv>();
    }}));

// What the spy agent saw.
struct Seen {
    int batches = 0;
    bool all_finite = true;
};

// Acts 0; updates every step; at update `nan_loss_at` reports loss/critic = NaN, at update
// `break_at` sets its network's weight to NaN with finite losses (a NaN gradient step).
class SpyAgent : public acerac::Agent {
  public:
    SpyAgent(std::shared_ptr<Seen> seen, int nan_loss_at, int break_at)
        : seen_(std::move(seen)), nan_loss_at_(nan_loss_at), break_at_(break_at), net_(2, 1) {}
    torch::Tensor act(const torch::Tensor& obs, const torch::Tensor&, acerac::ActMode) override {
        return torch::zeros({obs.size(0), 1});
    }
    void observe(const acerac::StepBatch& b) override {
        ++seen_->batches;
        for (const torch::Tensor& t : {b.obs, b.action, b.reward, b.next_obs})
            if (!torch::isfinite(t).all().item<bool>()) seen_->all_finite = false;
    }
    bool ready_to_update() const override { return true; }
    acerac::Metrics update() override {
        ++updates_;
        if (updates_ == break_at_) {
            torch::NoGradGuard no_grad;
            net_->weight.fill_(std::nan(""));
        }
        acerac::Metrics m;
        m.add("loss/actor", 0.5);
        m.add("loss/critic", updates_ == nan_loss_at_ ? std::nan("") : 1.0);
        return m;
    }
    void save(acerac::TensorArchive& archive) const override {
        auto state = acerac::StateArchive::writer(archive);
        state.module("net", *net_);
        int64_t updates = updates_;
        state.counter("updates", updates);
    }
    void load(const acerac::TensorArchive& archive) override {
        auto state = acerac::StateArchive::reader(archive);
        state.module("net", *net_);
        int64_t updates = 0;
        state.counter("updates", updates);
        updates_ = static_cast<int>(updates);
    }

  private:
    std::shared_ptr<Seen> seen_;
    int nan_loss_at_, break_at_, updates_ = 0;
    mutable torch::nn::Linear net_;  // StateArchive::module takes a non-const module
};

struct Outcome {
    std::string error;  // the RunFailure's message ("" when the run completed)
    int batches = 0;
    bool all_finite = true;
    int64_t checkpoint_step = -1;
};

// 100 steps with `num_envs` envs, a checkpoint every `checkpoint_every`.
Outcome train(const std::string& dir, int num_envs, int checkpoint_every, int nan_loss_at = 0,
              int break_at = 0) {
    auto seen = std::make_shared<Seen>();
    acerac::TrainerSetup setup;
    setup.options.steps(100).eval_every(1000).eval_episodes(1).num_envs(num_envs).log_every(10);
    setup.options.checkpoint_every(checkpoint_every).seed(0);
    setup.algo = "spy";
    setup.env_name = "NonFiniteTest";
    setup.agent = std::make_unique<SpyAgent>(seen, nan_loss_at, break_at);
    setup.run_dir = dir;
    setup.logger =
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
    Outcome out;
    try {
        acerac::Trainer(std::move(setup)).run();
    } catch (const RunFailure& e) {
        out.error = e.what();
    }
    out.batches = seen->batches;
    out.all_finite = seen->all_finite;
    const std::string path = dir + "/checkpoint.pt";
    if (std::filesystem::exists(path)) {
        const acerac::TensorArchive ar = acerac::load_checkpoint(path);
        torch::Tensor counters;
        ar.read("loop/counters", counters);
        out.checkpoint_step = counters[0].item<int64_t>();
    }
    return out;
}

}  // namespace

TEST_CASE("a non-finite observation or reward stops the run before the agent sees it",
          "[robust][nonfinite]") {
    struct Case {
        Inject inject;
        int at;
        std::string message;
        int batches;  // observed before the bad one
    };
    // Two envs, a checkpoint every 20 steps. Env 1's k-th step is the run's step 2k.
    const Case c = GENERATE(
        Case{Inject::kNanReward, 25, "non-finite reward (nan) of env 1 at step 50: ", 24},
        Case{Inject::kInfObs, 13, "non-finite next observation[1] (inf) of env 1 at step 26: ", 12},
        // Env 1's third episode starts at its step 21 from a NaN observation.
        Case{Inject::kNanResetObs, 0, "non-finite observation[0] (nan) of env 1 at step 42: ", 20});
    g_inject = c.inject;
    g_at = c.at;
    robust_test::TempDir dir;
    const Outcome out = train(dir.path, 2, 20);
    g_inject = Inject::kNone;
    CAPTURE(out.error);
    CHECK(out.error.find(c.message) == 0);
    CHECK(out.error.find("the run stops, its last checkpoint is kept") != std::string::npos);
    CHECK(out.batches == c.batches);
    CHECK(out.all_finite);
    // The last checkpoint before the failure (steps are counted in batches of 2).
    const int64_t failed_at = 2 * (c.batches + 1);
    CHECK(out.checkpoint_step == (failed_at - 1) / 20 * 20);
}

TEST_CASE("a non-finite value before the first checkpoint says that none is kept",
          "[robust][nonfinite]") {
    g_inject = Inject::kNanReward;
    g_at = 25;
    robust_test::TempDir dir;
    const Outcome out = train(dir.path, 2, 1000);  // the first checkpoint would be at step 1000
    g_inject = Inject::kNone;
    CHECK(out.error ==
          "non-finite reward (nan) of env 1 at step 50: the run stops (it has "
          "written no checkpoint yet)");
    CHECK(out.checkpoint_step < 0);
}

TEST_CASE("a non-finite loss stops training with the step and the metric's name",
          "[robust][nonfinite]") {
    robust_test::TempDir dir;
    // One env, an update per step, a checkpoint every 10 steps: the 35th update reports NaN.
    const Outcome out = train(dir.path, 1, 10, /*nan_loss_at=*/35);
    CAPTURE(out.error);
    CHECK(out.error.find("non-finite loss/critic (nan) in the update at step 35: ") == 0);
    CHECK(out.checkpoint_step == 30);
    // Without the injection the same run completes.
    robust_test::TempDir again;
    CHECK(train(again.path, 1, 10).error.empty());
}

TEST_CASE("a network broken by a non-finite step is never checkpointed", "[robust][nonfinite]") {
    // Update 25 sets a weight to NaN with finite losses; the checkpoint at step 30 is refused and
    // the one of step 20 stays byte for byte.
    robust_test::TempDir dir;
    const Outcome broken = train(dir.path, 1, 10, 0, /*break_at=*/25);
    CAPTURE(broken.error);
    CHECK(broken.error.find("checkpoint at step 30 not written: non-finite parameter "
                            "net/weight; the run stops, the previous checkpoint is kept") == 0);
    CHECK(broken.checkpoint_step == 20);
    CHECK_FALSE(std::filesystem::exists(dir.path + "/checkpoint.pt.tmp"));
    // Module-level: the check itself, outside any run.
    torch::nn::Linear net(2, 1);
    {
        torch::NoGradGuard no_grad;
        net->bias.fill_(std::numeric_limits<float>::infinity());
    }
    acerac::TensorArchive ar;
    auto state = acerac::StateArchive::writer(ar);
    CHECK_THROWS_WITH(state.module("critic", *net), "non-finite parameter critic/bias");
}
