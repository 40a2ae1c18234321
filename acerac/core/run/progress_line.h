// What a training run shows while it runs: steps, the mean return of the latest training
// episodes, the last evaluation and its step, steps/s and the time left. On a terminal one line
// redrawn in place (and every 30 s the same line in train.log); otherwise (a log file, a Slurm
// job) a log line every 30 s.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "acerac/core/run/episode_tracker.h"

namespace spdlog {
class logger;
}

namespace acerac {

// Seconds since construction (steady clock).
class Stopwatch {
  public:
    double seconds() const;

  private:
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// "1h05m" from one hour up, else "4m07s"; "?" for a negative or non-finite time.
std::string format_duration(double seconds);

// What the loop knows at a progress row, beyond the step.
struct ProgressStatus {
    int64_t last_eval_step = 0;
    double last_eval_return = 0;
    // A learning agent before its first update: that rate says nothing about the rest of the run,
    // so the ETA leaves it out.
    bool warming_up = false;
};

class ProgressLine {
  public:
    static constexpr int kRecentEpisodes = 10;    // the training return is their mean
    static constexpr double kRateSeconds = 60.0;  // time constant of the smoothed rate

    // start_step: where the run starts (0, or the checkpoint's step when resuming).
    ProgressLine(std::shared_ptr<spdlog::logger> logger, int64_t total_steps, int64_t start_step);
    // Training episodes that ended (their returns make the line's training return).
    void add_episodes(const std::vector<EndedEpisode>& ended);
    // Shows the run at `step`; returns the steps/s since the previous call (or construction).
    double update(int64_t step, const ProgressStatus& status);
    // The same at a given time (tests drive the clock).
    double update(int64_t step, const ProgressStatus& status,
                  std::chrono::steady_clock::time_point now);
    // Erases the terminal line, so that a log message starts on a clean line.
    void clear() const;

    // The line's text (without time stamp), and the time left from the smoothed learning rate
    // (NaN before the agent has learnt for a few seconds).
    std::string text(int64_t step, const ProgressStatus& status) const;
    double eta_seconds(int64_t step) const;

  private:
    void smooth_rate(double steps_per_s, double dt, bool warming_up);

    std::shared_ptr<spdlog::logger> logger_;
    std::shared_ptr<spdlog::logger> file_only_;  // the logger's file sinks, for a terminal run
    int64_t total_steps_;
    int64_t last_step_;
    bool tty_;
    Stopwatch run_time_;
    std::chrono::steady_clock::time_point last_update_ = std::chrono::steady_clock::now();
    double last_log_line_ = 0;  // run_time_ of the last logged line
    std::deque<double> recent_returns_;
    double rate_ = 0;             // smoothed steps/s while learning
    double rate_seconds_ = 0;     // seconds of learning behind rate_
    bool was_warming_up_ = true;  // the first interval holds the start-up
};

}  // namespace acerac
