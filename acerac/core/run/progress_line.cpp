#include "acerac/core/run/progress_line.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <numeric>

namespace acerac {

double Stopwatch::seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string format_duration(double s) {
    if (!std::isfinite(s) || s < 0) return "?";
    long t = static_cast<long>(s + 0.5);
    char buf[32];
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
    else
        std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
    return buf;
}

namespace {

// A logger writing to `logger`'s file sinks only (none when it has none).
std::shared_ptr<spdlog::logger> file_sinks_of(const std::shared_ptr<spdlog::logger>& logger) {
    std::vector<spdlog::sink_ptr> files;
    for (const auto& sink : logger->sinks()) {
        if (std::dynamic_pointer_cast<spdlog::sinks::basic_file_sink_mt>(sink))
            files.push_back(sink);
    }
    if (files.empty()) return nullptr;
    auto out = std::make_shared<spdlog::logger>("progress", files.begin(), files.end());
    out->set_pattern("[%Y-%m-%d %H:%M:%S] %v");
    out->flush_on(spdlog::level::info);
    return out;
}

}  // namespace

ProgressLine::ProgressLine(std::shared_ptr<spdlog::logger> logger, int64_t total_steps,
                           int64_t start_step)
    : logger_(std::move(logger)),
      total_steps_(total_steps),
      last_step_(start_step),
      tty_(::isatty(STDERR_FILENO)) {
    if (tty_) file_only_ = file_sinks_of(logger_);
}

void ProgressLine::add_episodes(const std::vector<EndedEpisode>& ended) {
    for (const EndedEpisode& e : ended) {
        recent_returns_.push_back(e.episode_return);
        if (recent_returns_.size() > kRecentEpisodes) recent_returns_.pop_front();
    }
}

void ProgressLine::smooth_rate(double steps_per_s, double dt, bool warming_up) {
    // The interval in which the warm-up ended is partly warm-up: it does not count either.
    const bool counts = !warming_up && !was_warming_up_;
    was_warming_up_ = warming_up;
    if (!counts || !(dt > 0) || !std::isfinite(steps_per_s)) return;
    const double w = rate_seconds_ == 0 ? 1.0 : 1.0 - std::exp(-dt / kRateSeconds);
    rate_ += w * (steps_per_s - rate_);
    rate_seconds_ += dt;
}

double ProgressLine::eta_seconds(int64_t step) const {
    if (rate_seconds_ < 5.0 || !(rate_ > 0)) return NAN;
    return static_cast<double>(total_steps_ - step) / rate_;
}

std::string ProgressLine::text(int64_t step, const ProgressStatus& status) const {
    std::string train = "train return ?";
    if (!recent_returns_.empty()) {
        const double mean = std::accumulate(recent_returns_.begin(), recent_returns_.end(), 0.0) /
                            static_cast<double>(recent_returns_.size());
        train = fmt::format("train return {:.1f} (last {})", mean, recent_returns_.size());
    }
    const std::string rate = status.warming_up   ? std::string("warm-up")
                             : rate_seconds_ > 0 ? fmt::format("{:.0f} steps/s", rate_)
                                                 : std::string("? steps/s");
    return fmt::format("{}/{} steps  {}  eval {:.1f} @ {}  {}  ETA {}", step, total_steps_, train,
                       status.last_eval_return, status.last_eval_step, rate,
                       format_duration(eta_seconds(step)));
}

double ProgressLine::update(int64_t step, const ProgressStatus& status) {
    return update(step, status, std::chrono::steady_clock::now());
}

double ProgressLine::update(int64_t step, const ProgressStatus& status,
                            std::chrono::steady_clock::time_point now) {
    const double dt = std::chrono::duration<double>(now - last_update_).count();
    const double sps = dt > 0 ? static_cast<double>(step - last_step_) / dt : 0;
    last_update_ = now;
    last_step_ = step;
    smooth_rate(sps, dt, status.warming_up);
    const bool log_now = run_time_.seconds() - last_log_line_ >= 30.0;
    if (log_now) last_log_line_ = run_time_.seconds();
    if (tty_) {
        std::fprintf(stderr, "\r\033[K%s", text(step, status).c_str());
        std::fflush(stderr);
        if (log_now && file_only_) file_only_->info("{}", text(step, status));
    } else if (log_now) {
        logger_->info("{}", text(step, status));
    }
    return sps;
}

void ProgressLine::clear() const {
    if (tty_) std::fprintf(stderr, "\r\033[K");
}

}  // namespace acerac
