#include "acerac/core/run/trainer.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>

#include <cmath>
#include <stdexcept>

#include "acerac/core/agent/learning_agent.h"
#include "acerac/core/agent/option_checks.h"
#include "acerac/core/base/stop_signals.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/run/episode_tracker.h"
#include "acerac/core/run/finite_checks.h"
#include "acerac/core/run/progress_line.h"
#include "acerac/core/run/run_setup.h"
#include "acerac/core/run/run_writers.h"
#include "acerac/core/run/time_scale.h"

namespace acerac {

void TrainOptions::check() const {
    if (steps_ > 0 && steps_ < num_envs_) {
        // One vector step advances every env: fewer steps than envs cannot be counted exactly.
        throw std::invalid_argument(
            "--steps " + std::to_string(steps_) + " is fewer than one step of all --num-envs " +
            std::to_string(num_envs_) + " envs (a vector step advances every env)");
    }
    if (record_every_ > 0 && record_every_ % eval_every_ != 0) {
        throw std::invalid_argument("--record-every must be a multiple of --eval-every (got " +
                                    std::to_string(record_every_) + " and " +
                                    std::to_string(eval_every_) + ")");
    }
}

namespace {

// One call of Trainer::run: the envs, the parts of training/ and the loop over them.
class TrainingRun {
  public:
    explicit TrainingRun(TrainerSetup& s)
        : s_(s),
          o_(s.options),
          train_env_(make_env(o_.num_envs())),
          eval_env_(make_env(o_.eval_episodes())),
          episodes_(static_cast<int>(o_.num_envs()), train_env_->spec().act_dim,
                    train_env_->spec().control_dt, o_.smoothness_cutoff_hz()),
          results_(s.run_dir),
          progress_(s.run_dir),
          checkpoint_(Checkpoint::path_in(s.run_dir), s.algo, s.env_name) {
        parts_.agent = s.agent.get();
        parts_.train_env = train_env_.get();
        parts_.eval_env = eval_env_.get();
        parts_.episodes = &episodes_;
    }

    TrainResult run() {
        const bool resumed = s_.resume && checkpoint_.exists();
        resumed ? resume() : start();
        StopSignals stop;
        try {
            loop(stop);
        } catch (const StopNow& e) {
            // Mid-way through an update or a save: that state is not saved, the last checkpoint
            // stands (the run's files are cut back to it on resume).
            s_.logger->info(
                "{}: stopped at once, mid-way through step {}, without a checkpoint; "
                "{}",
                e.what(), parts_.counters.step, last_checkpoint_words());
            out_.interrupted = true;
        }
        out_.steps = parts_.counters.step;
        out_.wall_time_s = elapsed_s();
        return out_;
    }

  private:
    // The words a stop without a checkpoint ends with.
    std::string last_checkpoint_words() const {
        if (!checkpoint_.exists())
            return "the run has no checkpoint yet: --resume " + s_.run_dir + " starts it over";
        return "continue from the last one with --resume " + s_.run_dir;
    }

    void loop(StopSignals& stop) {
        LoopCounters& c = parts_.counters;
        ProgressLine line(s_.logger, o_.steps(), c.step);
        Agent& agent = *s_.agent;
        const int n_envs = train_env_->num_envs();
        int64_t saved_at = -1;
        while (c.step < o_.steps()) {
            torch::Tensor actions =
                agent.act(train_env_->obs(), train_env_->episode_start(), ActMode::kExplore);
            const StepBatch& batch = train_env_->step(actions);
            c.step += n_envs;
            require_finite_batch(batch, c.step,
                                 checkpointed_);  // before anything enters the replay
            agent.observe(batch);
            episodes_.observe(batch);
            if (agent.ready_to_update()) {
                updated_ = true;
                Metrics metrics = agent.update();
                require_finite_metrics(metrics, c.step, checkpointed_);
                progress_.add_metrics(metrics);
            }
            if (c.step >= c.next_log) {
                c.next_log += o_.log_every();
                const std::vector<EndedEpisode> ended = episodes_.take_ended();
                line.add_episodes(ended);
                const double steps_per_s = line.update(c.step, progress_status());
                progress_.write(c.step, steps_per_s, ended, elapsed_s());
            }
            if (c.step >= c.next_eval) {
                c.next_eval += o_.eval_every();
                line.clear();
                evaluate_now();
            }
            if (o_.checkpoint_every() > 0 && c.step >= c.next_checkpoint) {
                c.next_checkpoint += o_.checkpoint_every();
                save_checkpoint();
                saved_at = c.step;
            }
            if (stop.received() != 0) {
                stop.answering();  // a second signal still cuts the save short
                save_checkpoint();
                line.clear();
                s_.logger->info(
                    "signal {}: checkpoint written at step {}; continue with --resume {}",
                    stop.received(), c.step, s_.run_dir);
                out_.interrupted = true;
                break;
            }
        }
        // The finished run's last state, so `evaluate` sees the final policy even when the run is
        // shorter than --checkpoint-every.
        if (!out_.interrupted && o_.checkpoint_every() > 0 && saved_at != c.step) save_checkpoint();
        line.clear();
    }

    ProgressStatus progress_status() const {
        ProgressStatus status;
        status.last_eval_step = last_eval_step_;
        status.last_eval_return = out_.last_eval.return_mean;
        // A learning agent's warm-up (before --learning-starts, a first rollout) is fast.
        status.warming_up = dynamic_cast<const LearningAgent*>(s_.agent.get()) && !updated_;
        return status;
    }

    std::unique_ptr<VecEnv> make_env(int64_t n) const {
        return make_vec_env(s_.env_name, run_env_options(o_), static_cast<int>(n),
                            static_cast<int>(o_.env_threads()));
    }

    // A new run: evaluation at step 0, then every eval_every steps.
    void start() {
        if (!s_.start_line.empty()) s_.logger->info("{}", s_.start_line);
        parts_.counters = {0, 0, 0, o_.log_every(), o_.checkpoint_every()};
        train_env_->reset(static_cast<uint64_t>(o_.seed()));
        evaluate_now();
        parts_.counters.next_eval = o_.eval_every();
    }

    // Continues from the checkpoint; the rows written after it are recomputed.
    void resume() {
        checkpoint_.load(parts_);
        checkpointed_ = true;
        LastEvalRow last;
        if (parts_.tables_recorded) {  // the files must be exactly what the checkpoint recorded
            last = results_.restore(parts_.results, checkpoint_.path());
            progress_.restore(parts_.progress, checkpoint_.path());
        } else {
            last = results_.resume_at(parts_.counters.step);
            progress_.resume_at(parts_.counters.step);
        }
        if (last.present) {
            out_.last_eval.return_mean = last.return_mean;
            out_.last_eval.return_std = last.return_std;
            out_.last_eval.length_mean = last.length_mean;
            last_eval_step_ = last.step;
        }
        // A checkpoint from before loop/wall_time_s: the last kept evaluation's time is a lower
        // bound.
        wall_before_s_ = !std::isnan(parts_.wall_time_s) ? parts_.wall_time_s
                         : last.present                  ? last.wall_time_s
                                                         : 0.0;
        if (!s_.start_line.empty()) s_.logger->info("{}", s_.start_line);
        s_.logger->info("resumed from {} at step {} (last eval {:.1f})", checkpoint_.path(),
                        parts_.counters.step, out_.last_eval.return_mean);
    }

    void evaluate_now() {
        LoopCounters& c = parts_.counters;
        // Evaluation k uses its own block of env seeds, far from the training seeds.
        const uint64_t seed = static_cast<uint64_t>(o_.seed()) + 1'000'000'000ULL +
                              static_cast<uint64_t>(c.eval_index * o_.eval_episodes());
        const EvalResult e = evaluate(*s_.agent, *eval_env_, static_cast<int>(o_.eval_episodes()),
                                      seed, o_.smoothness_cutoff_hz());
        ++c.eval_index;
        results_.write(c.step, e, episodes_.take_smoothness(), elapsed_s());
        s_.logger->info("eval @ {} steps: return {:.2f} ± {:.2f}, length {:.1f}", c.step,
                        e.return_mean, e.return_std, e.length_mean);
        out_.last_eval = e;
        last_eval_step_ = c.step;
        if (s_.after_evaluation) s_.after_evaluation(*s_.agent, c.step, seed);
    }

    // Training wall time, across resumes.
    double elapsed_s() const { return wall_before_s_ + clock_.seconds(); }

    void save_checkpoint() {
        results_.sync();  // what the checkpoint records is on disk before it
        progress_.sync();
        parts_.results = results_.record();
        parts_.progress = progress_.record();
        parts_.wall_time_s = elapsed_s();
        checkpoint_.save(parts_);
        checkpointed_ = true;
    }

    TrainerSetup& s_;
    const TrainOptions& o_;
    Stopwatch clock_;
    double wall_before_s_ = 0;  // of the invocations before this one
    std::unique_ptr<VecEnv> train_env_, eval_env_;
    EpisodeTracker episodes_;
    ResultsWriter results_;
    ProgressWriter progress_;
    Checkpoint checkpoint_;
    bool checkpointed_ = false;  // a checkpoint of this run exists (written or resumed from)
    bool updated_ = false;       // the agent has updated in this process
    int64_t last_eval_step_ = 0;
    CheckpointParts parts_;
    TrainResult out_;
};

}  // namespace

Trainer::Trainer(TrainerSetup setup) : s_(std::move(setup)) {}

TrainResult Trainer::run() { return TrainingRun(s_).run(); }

}  // namespace acerac
