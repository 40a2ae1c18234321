// The training loop's parts (acerac/core/run/): evaluation against a hand computation, the
// episode tracker, the run-folder writers, and the checkpoint (round trip into fresh parts,
// corrupt and mismatched files, an older layout).
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>
#include <torch/torch.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "acerac/core/agent/agent.h"
#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/base/stop_signals.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/env/vec_env.h"
#include "acerac/core/run/checkpoint.h"
#include "acerac/core/run/episode_tracker.h"
#include "acerac/core/run/evaluation.h"
#include "acerac/core/run/progress_line.h"
#include "acerac/core/run/run_files.h"
#include "acerac/core/run/run_writers.h"
#include "tests/support/temp_dir.h"
#include "toy_envs.h"

namespace fs = std::filesystem;
using acerac::ActMode;
using acerac::Agent;
using acerac::agent_registry;
using acerac::AgentContext;
using acerac::Checkpoint;
using acerac::CheckpointParts;
using acerac::EndedEpisode;
using acerac::Env;
using acerac::EnvSpec;
using acerac::EpisodeTracker;
using acerac::EpisodeTrackerState;
using acerac::EvalResult;
using acerac::evaluate;
using acerac::join;
using acerac::LastEvalRow;
using acerac::make_vec_env;
using acerac::Metrics;
using acerac::ProgressWriter;
using acerac::read_file;
using acerac::results_columns;
using acerac::ResultsWriter;
using acerac::SmoothnessStats;
using acerac::StepBatch;
using acerac::StepOutcome;
using acerac::TensorArchive;
using acerac::VecEnv;
using acerac::write_file_atomic;
using acerac::testing::CountingEnv;
using acerac::testing::TempDir;

namespace {

// Episode length 2 + (seed mod 4), then terminated; reward = the step's number (1, 2, ...), so an
// episode of length L returns L(L+1)/2.
class SeedLengthEnv : public Env {
  public:
    SeedLengthEnv() {
        spec_.name = "SeedLength";
        spec_.obs_dim = 1;
        spec_.act_dim = 2;
        spec_.action_low = {-1, -1};
        spec_.action_high = {1, 1};
        spec_.max_episode_steps = 100;
        spec_.control_dt = 0.1;
    }
    const EnvSpec& spec() const override { return spec_; }

  protected:
    void do_reset(std::optional<uint64_t> seed, float* obs) override {
        if (seed) length_ = 2 + static_cast<int>(*seed % 4);
        t_ = 0;
        obs[0] = 0;
    }
    StepOutcome do_step(const double*, float* obs, double*) override {
        obs[0] = static_cast<float>(++t_);
        return {static_cast<double>(t_), t_ == length_, false};
    }
    bool do_save_state(std::string& bytes) const override {
        bytes += std::to_string(length_) + " " + std::to_string(t_);
        return true;
    }
    bool do_load_state(const std::string& bytes) override {
        return std::sscanf(bytes.c_str(), "%d %d", &length_, &t_) == 2;
    }

  private:
    EnvSpec spec_;
    int length_ = 2, t_ = 0;
};

// Acts the constant `value` deterministically; explores value + its own noise. Saves both.
class ConstantAgent : public Agent {
  public:
    ConstantAgent(int act_dim, float value) : act_dim_(act_dim), value_(value) {}
    torch::Tensor act(const torch::Tensor& obs, const torch::Tensor&, ActMode mode) override {
        auto a = torch::full({obs.size(0), act_dim_}, value_);
        if (mode == ActMode::kExplore) a += 0.1 * torch::randn({obs.size(0), act_dim_});
        return a;
    }
    void observe(const StepBatch&) override { ++observed_; }
    bool ready_to_update() const override { return false; }
    Metrics update() override { return {}; }
    void save(TensorArchive& ar) const override {
        ar.write("value", torch::tensor(value_));
        ar.write("observed", torch::tensor(observed_));
    }
    void load(const TensorArchive& ar) override {
        torch::Tensor v, n;
        ar.read("value", v);
        ar.read("observed", n);
        value_ = v.item<float>();
        observed_ = n.item<int64_t>();
    }
    float value() const { return value_; }
    int64_t observed() const { return observed_; }

  private:
    int act_dim_;
    float value_;
    int64_t observed_ = 0;
};

std::unique_ptr<VecEnv> seed_length_env(int n) {
    std::vector<std::unique_ptr<Env>> envs;
    for (int i = 0; i < n; ++i) envs.push_back(std::make_unique<SeedLengthEnv>());
    return std::make_unique<VecEnv>(std::move(envs), 1);
}

bool same_state(const EpisodeTrackerState& a, const EpisodeTrackerState& b) {
    if (a.running_actions != b.running_actions || a.ended.size() != b.ended.size()) return false;
    for (size_t k = 0; k < a.ended.size(); ++k) {
        if (a.ended[k].episode_return != b.ended[k].episode_return ||
            a.ended[k].length != b.ended[k].length ||
            a.ended[k].terminated != b.ended[k].terminated)
            return false;
    }
    if (a.smoothness_raw.size() != b.smoothness_raw.size()) return false;
    for (size_t k = 0; k < a.smoothness_raw.size(); ++k) {
        const double x = a.smoothness_raw[k], y = b.smoothness_raw[k];
        if (!(x == y || (std::isnan(x) && std::isnan(y)))) return false;
    }
    return true;
}

}  // namespace

TEST_CASE("evaluate: mean, population sd and lengths of the first `episodes` slots",
          "[training][evaluate]") {
    // 4 slots, 3 episodes; seeds 8, 9, 10 give lengths 2, 3, 4 and returns 3, 6, 10.
    auto env = seed_length_env(4);
    ConstantAgent agent(2, 0.25f);
    const EvalResult r = evaluate(agent, *env, 3, 8);
    REQUIRE(r.returns == std::vector<double>{3, 6, 10});
    CHECK(r.lengths == std::vector<double>{2, 3, 4});
    const double mean = 19.0 / 3.0;
    const double var =
        ((3 - mean) * (3 - mean) + (6 - mean) * (6 - mean) + (10 - mean) * (10 - mean)) / 3.0;
    CHECK(r.return_mean == Approx(mean));
    CHECK(r.return_std == Approx(std::sqrt(var)));
    CHECK(r.length_mean == Approx(3.0));
    CHECK(r.smoothness.msd == 0.0);  // constant actions
    CHECK(agent.observed() == 0);    // evaluation does not feed the agent
    CHECK_THROWS_AS(evaluate(agent, *env, 5, 0), std::logic_error);
}

TEST_CASE("episode tracker: returns, lengths and how episodes ended, across resets",
          "[training][episode_tracker]") {
    // env 0 terminates at step 3; env 1 is truncated by its limit of 4 steps.
    std::vector<std::unique_ptr<Env>> envs;
    envs.push_back(std::make_unique<CountingEnv>(10, 3));
    envs.push_back(std::make_unique<CountingEnv>(4, 0));
    VecEnv env(std::move(envs), 1);
    env.reset(0);
    EpisodeTracker tracker(2, 1, 1.0, 0.25);
    // Action a on every step: reward a + t, so an episode of length L returns aL + L(L+1)/2.
    for (int t = 0; t < 8; ++t) tracker.observe(env.step(torch::full({2, 1}, 0.5)));
    std::vector<EndedEpisode> ended = tracker.take_ended();
    // By step order: env 0 at steps 3 and 6, env 1 at steps 4 and 8.
    REQUIRE(ended.size() == 4);
    const double r3 = 0.5 * 3 + 6, r4 = 0.5 * 4 + 10;
    CHECK(ended[0].length == 3);
    CHECK(ended[0].terminated);
    CHECK(ended[0].episode_return == Approx(r3));
    CHECK(ended[1].length == 4);
    CHECK_FALSE(ended[1].terminated);
    CHECK(ended[1].episode_return == Approx(r4));
    CHECK(ended[2].length == 3);
    CHECK(ended[2].terminated);
    CHECK(ended[3].length == 4);
    CHECK_FALSE(ended[3].terminated);
    CHECK(tracker.take_ended().empty());
    // Env 0's third episode has run 2 steps; env 1's has just ended.
    const EpisodeTrackerState s = tracker.state();
    CHECK(s.running_actions[0] == std::vector<float>{0.5f, 0.5f});
    CHECK(s.running_actions[1].empty());
    // Constant actions: perfectly smooth, weighted over 3 + 4 + 3 + 4 steps.
    const SmoothnessStats smooth = tracker.take_smoothness();
    CHECK(smooth.msd == 0.0);
    CHECK(std::isnan(tracker.take_smoothness().msd));  // taken: none since
    CHECK_THROWS_AS(tracker.set_state(EpisodeTrackerState{{{}, {}, {}}, {}, {0, 0, 0}}),
                    std::invalid_argument);
}

TEST_CASE("episode tracker: the behaviour policy's smoothness is length-weighted",
          "[training][episode_tracker]") {
    std::vector<std::unique_ptr<Env>> envs;
    envs.push_back(std::make_unique<CountingEnv>(2, 0));
    VecEnv env(std::move(envs), 1);
    env.reset(0);
    EpisodeTracker tracker(1, 1, 1.0, 0.25);
    // Episode 1: actions 0, 1 (msd 1); episode 2: 0, 0 (msd 0). Both length 2: mean 0.5.
    for (float a : {0.0f, 1.0f, 0.0f, 0.0f}) tracker.observe(env.step(torch::full({1, 1}, a)));
    CHECK(tracker.take_smoothness().msd == Approx(0.5));
}

TEST_CASE("results.csv and progress.csv writers", "[training][run_writers]") {
    TempDir dir("writers");
    const std::string run = dir.path.string();
    ResultsWriter results(run);
    EvalResult e;
    e.return_mean = -100, e.return_std = 5, e.length_mean = 200;
    e.smoothness = {0.5, 0.25};
    results.write(0, e, {std::nan(""), std::nan("")}, 1.5);
    const std::string text = read_file(run + "/results.csv");
    CHECK(text.rfind(join(results_columns(), ",") + "\n0,-100,5,200,1.5,0.5,0.25,nan,nan", 0) == 0);

    ProgressWriter progress(run);
    progress.write(10, 100, {{-5, 3, true}, {-7, 4, false}}, 2);  // no metrics yet
    Metrics m1, m2;
    m1.add("loss/x", 1.0);
    m2.add("loss/x", 3.0);
    m2.add("train/y", 8.0);
    progress.add_metrics(m1);
    progress.add_metrics(m2);
    progress.write(20, 100, {}, 3);  // loss/x: mean of 1 and 3; train/y: once
    progress.write(30, 100, {}, 4);  // nothing since: NaN
    CHECK(read_file(run + "/progress.csv") ==
          "time_step,steps_per_s,train_return_mean,train_episodes,wall_time_s,loss/x,train/y\n"
          "10,100,-6,2,2,nan,nan\n20,100,nan,0,3,2,8\n30,100,nan,0,4,nan,nan\n");

    // Resuming at step 20 keeps the rows up to it, the metric columns included.
    ProgressWriter resumed(run);
    resumed.resume_at(20);
    resumed.add_metrics(m1);
    resumed.write(30, 50, {}, 5);
    CHECK(read_file(run + "/progress.csv") ==
          "time_step,steps_per_s,train_return_mean,train_episodes,wall_time_s,loss/x,train/y\n"
          "10,100,-6,2,2,nan,nan\n20,100,nan,0,3,2,8\n30,50,nan,0,5,1,nan\n");
    // Resuming results.csv gives back the last row kept (the progress line shows its return).
    results.write(10, {-50, 4, 180, {}, {}, {}}, {std::nan(""), std::nan("")}, 7.25);
    ResultsWriter resumed_results(run);
    const LastEvalRow last = resumed_results.resume_at(10);
    CHECK(last.present);
    CHECK(last.return_mean == -50);
    CHECK(last.return_std == 4);
    CHECK(last.length_mean == 180);
    CHECK(last.wall_time_s == 7.25);
    CHECK(resumed_results.resume_at(5).return_mean == -100);  // the row at 10 dropped
    ResultsWriter results2(run);
    CHECK_FALSE(results2.resume_at(-1).present);
    CHECK(read_file(run + "/results.csv") == join(results_columns(), ",") + "\n");
}

TEST_CASE("checkpoint: save, load into fresh parts, everything equal", "[training][checkpoint]") {
    TempDir dir("ckpt");
    const std::string path = Checkpoint::path_in(dir.path.string());
    auto train_env = make_vec_env("Pendulum", {}, 2, 1);
    auto eval_env = make_vec_env("Pendulum", {}, 2, 1);
    auto spec = train_env->spec();
    AgentContext context{spec, 2, 7, 1};
    auto agent = agent_registry().get("sac").make_factory()->make(context);
    EpisodeTracker tracker(2, spec.act_dim, spec.control_dt, 5.0);
    torch::manual_seed(5);
    train_env->reset(3);
    for (int t = 0; t < 230; ++t) {  // one episode of each env ended, the next running
        auto a = agent->act(train_env->obs(), train_env->episode_start(), ActMode::kExplore);
        const StepBatch& b = train_env->step(a);
        agent->observe(b);
        tracker.observe(b);
    }
    evaluate(*agent, *eval_env, 2, 1000);
    CheckpointParts parts;
    parts.counters = {460, 1, 600, 500, 900};
    parts.wall_time_s = 12.75;
    parts.agent = agent.get();
    parts.train_env = train_env.get();
    parts.eval_env = eval_env.get();
    parts.episodes = &tracker;
    const Checkpoint checkpoint(path, "sac", "Pendulum");
    CHECK_FALSE(checkpoint.exists());
    checkpoint.save(parts);
    CHECK(checkpoint.exists());
    CHECK_FALSE(fs::exists(path + ".tmp"));
    const torch::Tensor rng_at_save = at::detail::getDefaultCPUGenerator().get_state();

    // Fresh parts: another seed, other envs' states, the global generator moved on.
    auto train2 = make_vec_env("Pendulum", {}, 2, 1);
    auto eval2 = make_vec_env("Pendulum", {}, 2, 1);
    train2->reset(99);
    auto agent2 = agent_registry().get("sac").make_factory()->make({spec, 2, 8, 1});
    EpisodeTracker tracker2(2, spec.act_dim, spec.control_dt, 5.0);
    torch::manual_seed(123);
    CheckpointParts loaded;
    loaded.agent = agent2.get();
    loaded.train_env = train2.get();
    loaded.eval_env = eval2.get();
    loaded.episodes = &tracker2;
    checkpoint.load(loaded);

    CHECK(loaded.counters == parts.counters);
    CHECK(loaded.wall_time_s == 12.75);
    CHECK(torch::equal(at::detail::getDefaultCPUGenerator().get_state(), rng_at_save));
    CHECK(same_state(tracker2.state(), tracker.state()));
    CHECK(tracker.state().ended.size() == 2);
    CHECK(torch::equal(train2->obs(), train_env->obs()));
    CHECK(torch::equal(train2->episode_start(), train_env->episode_start()));
    // Envs and agents continue identically: the same explored actions, the same steps.
    for (int t = 0; t < 200; ++t) {
        auto a1 = agent->act(train_env->obs(), train_env->episode_start(), ActMode::kExplore);
        auto a2 = agent2->act(train2->obs(), train2->episode_start(), ActMode::kExplore);
        REQUIRE(torch::equal(a1, a2));
        const StepBatch& b1 = train_env->step(a1);
        const StepBatch& b2 = train2->step(a2);
        REQUIRE(torch::equal(b1.next_obs, b2.next_obs));
        REQUIRE(torch::equal(b1.reward, b2.reward));
        tracker.observe(b1);
        tracker2.observe(b2);
    }
    CHECK(same_state(tracker2.state(), tracker.state()));
    const EvalResult e1 = evaluate(*agent, *eval_env, 2, 2000);
    const EvalResult e2 = evaluate(*agent2, *eval2, 2, 2000);
    CHECK(e1.returns == e2.returns);

    // The agent alone (as `acerac evaluate` loads it): counters read, nothing else touched.
    auto agent3 = agent_registry().get("sac").make_factory()->make({spec, 2, 9, 1});
    CheckpointParts agent_only;
    agent_only.agent = agent3.get();
    agent_only.global_rng = false;
    const torch::Tensor rng_before = at::detail::getDefaultCPUGenerator().get_state();
    checkpoint.load(agent_only);
    CHECK(agent_only.counters.step == 460);
    CHECK(agent_only.wall_time_s == 12.75);
    CHECK(torch::equal(at::detail::getDefaultCPUGenerator().get_state(), rng_before));
    // A wall time that is no clock reading counts as absent (the trainer falls back to
    // results.csv) rather than failing the resume.
    parts.wall_time_s = -3;
    checkpoint.save(parts);
    checkpoint.load(agent_only);
    CHECK(std::isnan(agent_only.wall_time_s));
}

TEST_CASE("checkpoint: truncated, corrupt and other runs' files give one clear error",
          "[training][checkpoint]") {
    TempDir dir("ckpt_bad");
    const std::string path = Checkpoint::path_in(dir.path.string());
    auto env = seed_length_env(1);
    env->reset(0);
    ConstantAgent agent(2, 0.5f);
    EpisodeTracker tracker(1, 2, 0.1, 1.0);
    CheckpointParts parts;
    parts.agent = &agent;
    parts.train_env = env.get();
    parts.episodes = &tracker;
    Checkpoint(path, "const", "SeedLength").save(parts);
    const std::string bytes = read_file(path);

    auto load = [&](const std::string& algo, const std::string& env_name, CheckpointParts p) {
        Checkpoint(path, algo, env_name).load(p);
    };
    SECTION("truncated") {
        write_file_atomic(path, bytes.substr(0, bytes.size() / 2));
        CHECK_THROWS_WITH(load("const", "SeedLength", parts),
                          Catch::StartsWith("corrupt or truncated checkpoint " + path));
    }
    SECTION("garbage") {
        write_file_atomic(path, std::string(4096, 'x'));
        CHECK_THROWS_WITH(load("const", "SeedLength", parts),
                          Catch::StartsWith("corrupt or truncated checkpoint " + path));
    }
    SECTION("missing file") {
        fs::remove(path);
        CHECK_THROWS_WITH(load("const", "SeedLength", parts),
                          Catch::StartsWith("cannot read checkpoint " + path + ": "));
    }
    SECTION("another run's") {
        CHECK_THROWS_WITH(
            load("sac", "SeedLength", parts),
            "checkpoint " + path + " is for --algo const --env SeedLength, not sac on SeedLength");
    }
    SECTION("parts it does not hold, or of another size") {
        CheckpointParts more = parts;
        auto eval_env = seed_length_env(1);
        more.eval_env = eval_env.get();  // not saved
        CHECK_THROWS_WITH(load("const", "SeedLength", more),
                          Catch::StartsWith("checkpoint " + path + " does not match this run: "));
        EpisodeTracker two(2, 2, 0.1, 1.0);
        CheckpointParts other = parts;
        other.episodes = &two;
        CHECK_THROWS_WITH(load("const", "SeedLength", other),
                          Catch::StartsWith("checkpoint " + path + " does not match this run: "));
    }
}

TEST_CASE("checkpoint: the older layout (3 smoothness sums, no ended episodes) still loads",
          "[training][checkpoint]") {
    TempDir dir("ckpt_old");
    const std::string path = Checkpoint::path_in(dir.path.string());
    auto env = seed_length_env(1);
    env->reset(0);
    ConstantAgent agent(2, 0.75f);
    // The keys as the trainer wrote them before the mean frequency and the ended episodes.
    TensorArchive ar, env_ar, agent_ar;
    ar.write("meta/algo", std::string("const"));
    ar.write("meta/env", std::string("SeedLength"));
    ar.write("loop/counters",
             torch::tensor({int64_t{40}, int64_t{2}, int64_t{60}, int64_t{50}, int64_t{80}}));
    ar.write("loop/torch_rng", at::detail::getDefaultCPUGenerator().get_state());
    ar.write("loop/train_smoothness", torch::tensor({0.5, 0.25, 2.0}, torch::kFloat64));
    ar.write("loop/episode_actions0", torch::tensor({0.1f, 0.2f}));
    env->save(env_ar);
    ar.write("train_env", env_ar);
    agent.save(agent_ar);
    ar.write("agent", agent_ar);
    write_file_atomic(path, ar.to_bytes());

    ConstantAgent fresh(2, 0.0f);
    auto env2 = seed_length_env(1);
    EpisodeTracker tracker(1, 2, 0.1, 1.0);
    CheckpointParts parts;
    parts.agent = &fresh;
    parts.train_env = env2.get();
    parts.episodes = &tracker;
    Checkpoint(path, "const", "SeedLength").load(parts);
    CHECK(parts.counters.step == 40);
    CHECK(parts.counters.next_checkpoint == 80);
    CHECK(std::isnan(parts.wall_time_s));  // the trainer falls back to results.csv's last row
    CHECK(fresh.value() == 0.75f);
    CHECK(tracker.state().running_actions[0] == std::vector<float>{0.1f, 0.2f});
    CHECK(tracker.state().ended.empty());
    const SmoothnessStats s = tracker.take_smoothness();
    CHECK(s.msd == 0.25);
    CHECK(s.hf_power_share == 0.125);
    CHECK(std::isnan(s.mean_freq_hz));  // unknown for the episodes before the checkpoint
}

TEST_CASE("stop signals: the first waits for the step, a second cuts long work short",
          "[training][signals]") {
    {
        acerac::StopSignals stop;
        acerac::check_stop_now();  // no signal: nothing happens
        std::raise(SIGTERM);
        CHECK(stop.received() == SIGTERM);
        acerac::check_stop_now();  // within the grace: the step may finish
        std::raise(SIGINT);
        try {
            acerac::check_stop_now();
            FAIL("a second signal did not stop the work");
        } catch (const acerac::StopNow& e) {
            CHECK(e.signal() == SIGINT);
            CHECK(std::string(e.what()) == "a second signal 2");
        }
    }
    // A new StopSignals starts clean: the earlier signals are forgotten.
    acerac::StopSignals again;
    CHECK(again.received() == 0);
    acerac::check_stop_now();
}

TEST_CASE("stop signals: a save cut short leaves the last checkpoint as it was",
          "[training][signals][checkpoint]") {
    TempDir dir("ckpt_stop");
    const std::string path = Checkpoint::path_in(dir.path.string());
    auto env = acerac::make_vec_env("Pendulum", {}, 3, 1);
    env->reset(0);
    ConstantAgent agent(1, 0.5f);
    CheckpointParts parts;
    parts.agent = &agent;
    parts.train_env = env.get();
    Checkpoint(path, "const", "Pendulum").save(parts);
    const std::string before = read_file(path);
    env->step(torch::zeros({3, 1}));

    acerac::StopSignals stop;
    std::raise(SIGTERM);
    stop.answering();  // the loop answers the first signal by saving ...
    Checkpoint(path, "const", "Pendulum").save(parts);
    const std::string answered = read_file(path);
    CHECK(answered != before);
    std::raise(SIGTERM);  // ... and a second one cuts that save short
    env->step(torch::zeros({3, 1}));
    CHECK_THROWS_AS(Checkpoint(path, "const", "Pendulum").save(parts), acerac::StopNow);
    CHECK(read_file(path) == answered);
    CHECK_FALSE(std::filesystem::exists(path + ".tmp"));
    acerac::TensorArchive archive;
    CHECK_THROWS_AS(env->save(archive), acerac::StopNow);  // the envs' states alike
}

TEST_CASE("progress line: recent training return, last evaluation, an ETA without the warm-up",
          "[training][progress]") {
    auto logger =
        std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
    acerac::ProgressLine line(logger, 100'000, 0);
    using clock = std::chrono::steady_clock;
    const clock::time_point t0 = clock::now();
    auto at = [&](double s) {
        return t0 + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(s));
    };
    acerac::ProgressStatus warm{0, -1234.5, true};
    // The warm-up runs at 100,000 steps/s: no ETA from that.
    line.update(1000, warm, at(0.01));
    line.update(2000, warm, at(0.02));
    CHECK(std::isnan(line.eta_seconds(2000)));
    CHECK_THAT(line.text(2000, warm), Catch::Contains("warm-up") && Catch::Contains("ETA ?"));
    // Learning at 1000 steps/s; the interval in which the warm-up ended does not count.
    acerac::ProgressStatus learning{2000, -900.0, false};
    line.update(3000, learning, at(0.5));
    for (int k = 1; k <= 8; ++k) line.update(3000 + 1000 * k, learning, at(0.5 + k));
    CHECK(line.eta_seconds(11'000) == Approx(89.0).epsilon(1e-9));  // 89,000 steps at 1000/s

    std::vector<acerac::EndedEpisode> ended;
    for (int r = 1; r <= 12; ++r) ended.push_back({static_cast<double>(r), 200, false});
    line.add_episodes(ended);
    // The last 10 episodes' mean (3..12), the last evaluation with its step.
    CHECK(line.text(11'000, learning) ==
          "11000/100000 steps  train return 7.5 (last 10)  eval -900.0 @ 2000  1000 steps/s  "
          "ETA 1m29s");
}
