#include "acerac/core/base/stop_signals.h"

#include <atomic>
#include <csignal>
#include <ctime>
#include <string>

namespace acerac {

namespace {

// Lock-free atomics, so safe to store from a handler (as clock_gettime is to call).
std::atomic<int> g_stop_signal{0};
std::atomic<int> g_signal_count{0};
std::atomic<long long> g_first_signal_ns{0};
std::atomic<bool> g_answering{false};

long long monotonic_ns() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<long long>(t.tv_sec) * 1'000'000'000LL + t.tv_nsec;
}

extern "C" void on_stop_signal(int sig) {
    if (g_signal_count.fetch_add(1) == 0) g_first_signal_ns.store(monotonic_ns());
    g_stop_signal.store(sig);
}

}  // namespace

StopSignals::StopSignals() {
    g_stop_signal.store(0);
    g_signal_count.store(0);
    g_answering.store(false);
    old_int_ = std::signal(SIGINT, on_stop_signal);
    old_term_ = std::signal(SIGTERM, on_stop_signal);
}

StopSignals::~StopSignals() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
    g_signal_count.store(0);
}

int StopSignals::received() const { return g_stop_signal.load(); }

void StopSignals::answering() { g_answering.store(true); }

void check_stop_now() {
    const int count = g_signal_count.load(std::memory_order_relaxed);
    if (count == 0) return;
    const int sig = g_stop_signal.load();
    if (count >= 2) throw StopNow(sig, "a second signal " + std::to_string(sig));
    const double waited = static_cast<double>(monotonic_ns() - g_first_signal_ns.load()) * 1e-9;
    if (!g_answering.load() && waited > kStopGraceSeconds) {
        throw StopNow(sig, "signal " + std::to_string(sig) + " waited " +
                               std::to_string(static_cast<int>(waited)) + " s");
    }
}

}  // namespace acerac
