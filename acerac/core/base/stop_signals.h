// SIGINT and SIGTERM while training: the handlers only record the signal; the loop asks
// received() after each step and stops with a checkpoint. Long work inside one step (an update of
// many gradient steps, a checkpoint save) calls check_stop_now() and gives up mid-way when the
// stop cannot wait (docs/training.md#stopping).
#pragma once

#include <stdexcept>

namespace acerac {

// How long the first signal waits for the step it arrived in to end, in seconds.
constexpr double kStopGraceSeconds = 2.0;

// Installs the handlers for its lifetime (clearing any earlier signal) and restores the previous
// ones when destroyed. One at a time: the recorded signal is process-wide.
class StopSignals {
  public:
    StopSignals();
    ~StopSignals();
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

    // The last signal received since construction, 0 if none.
    int received() const;
    // The loop is answering the signal (writing its checkpoint): from now on only a second signal
    // cuts work short.
    void answering();

  private:
    void (*old_int_)(int);
    void (*old_term_)(int);
};

// Thrown by check_stop_now(): the work in hand is left unfinished and is not saved.
class StopNow : public std::runtime_error {
  public:
    StopNow(int signal, const std::string& why) : std::runtime_error(why), signal_(signal) {}
    int signal() const { return signal_; }

  private:
    int signal_;
};

// Throws StopNow when a second signal arrived, or the first one more than kStopGraceSeconds ago
// while the loop is not answering it yet. One atomic load when no signal came.
void check_stop_now();

}  // namespace acerac
