#include "acerac/core/trainer.h"

#include <spdlog/spdlog.h>
#include <torch/torch.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

#include "acerac/core/run_files.h"
#include "acerac/core/strings.h"

namespace acerac {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

// Mean of metrics accumulated between two progress rows.
struct MetricAccumulator {
    std::vector<std::string> names;
    std::vector<double> sums;
    long count = 0;
    void add(const Metrics& m) {
        if (names.empty())
            for (const auto& [k, v] : m.values) names.push_back(k), sums.push_back(0.0);
        for (size_t i = 0; i < m.values.size() && i < sums.size(); ++i)
            sums[i] += m.values[i].second;
        ++count;
    }
    double mean(size_t i) const { return count ? sums[i] / count : std::nan(""); }
    void clear() {
        std::fill(sums.begin(), sums.end(), 0.0);
        count = 0;
    }
};

}  // namespace

void TrainOptions::validate() const {
    auto positive = [](const char* name, int64_t v, int64_t min) {
        if (v < min) {
            throw std::invalid_argument("--" + kebab(name) + " must be >= " + std::to_string(min) +
                                        " (got " + std::to_string(v) + ")");
        }
    };
    positive("steps", steps_, 0);
    positive("seed", seed_, 0);
    positive("eval_every", eval_every_, 1);
    positive("eval_episodes", eval_episodes_, 1);
    positive("num_envs", num_envs_, 1);
    positive("env_threads", env_threads_, 1);
    positive("log_every", log_every_, 1);
    positive("time_scale", time_scale_, 1);
}

const std::vector<std::string>& results_columns() {
    static const std::vector<std::string> cols = {
        "time_step", "eval_return_mean", "eval_return_std", "eval_length_mean", "wall_time_s"};
    return cols;
}

EvalResult evaluate(Agent& agent, VecEnv& env, int episodes, uint64_t seed) {
    if (env.num_envs() < episodes) throw std::logic_error("evaluate: too few env slots");
    torch::NoGradGuard no_grad;
    env.reset(seed);
    const int n = env.num_envs();
    std::vector<bool> done(n, false);
    std::vector<double> returns(n, 0.0), lengths(n, 0.0);
    int remaining = episodes;
    while (remaining > 0) {
        torch::Tensor actions = agent.act(env.obs(), env.episode_start(), ActMode::kDeterministic);
        const StepBatch& b = env.step(actions);
        auto reward = b.reward.accessor<float, 1>();
        auto term = b.terminated.accessor<bool, 1>();
        auto trunc = b.truncated.accessor<bool, 1>();
        auto ep_return = b.episode_return.accessor<double, 1>();
        auto ep_length = b.episode_length.accessor<int64_t, 1>();
        for (int i = 0; i < episodes; ++i) {
            if (done[i]) continue;
            (void)reward;
            if (term[i] || trunc[i]) {
                done[i] = true;
                returns[i] = ep_return[i];
                lengths[i] = static_cast<double>(ep_length[i]);
                --remaining;
            }
        }
    }
    EvalResult r;
    r.returns.assign(returns.begin(), returns.begin() + episodes);
    r.lengths.assign(lengths.begin(), lengths.begin() + episodes);
    double s = 0, s2 = 0, l = 0;
    for (int i = 0; i < episodes; ++i) s += r.returns[i], l += r.lengths[i];
    r.return_mean = s / episodes;
    for (int i = 0; i < episodes; ++i)
        s2 += (r.returns[i] - r.return_mean) * (r.returns[i] - r.return_mean);
    r.return_std = std::sqrt(s2 / episodes);  // population sd, as the authors' results.csv
    r.length_mean = l / episodes;
    return r;
}

Trainer::Trainer(TrainOptions options, std::string env_name, std::unique_ptr<Agent> agent,
                 std::string run_dir, std::shared_ptr<spdlog::logger> logger)
    : options_(std::move(options)),
      env_name_(std::move(env_name)),
      agent_(std::move(agent)),
      run_dir_(std::move(run_dir)),
      logger_(std::move(logger)) {}

TrainResult Trainer::run() {
    const auto t0 = std::chrono::steady_clock::now();
    EnvOptions env_options;
    env_options.time_scale = static_cast<int>(options_.time_scale());
    auto train_env = make_vec_env(env_name_, env_options, static_cast<int>(options_.num_envs()),
                                  static_cast<int>(options_.env_threads()));
    auto eval_env = make_vec_env(env_name_, env_options, static_cast<int>(options_.eval_episodes()),
                                 static_cast<int>(options_.env_threads()));
    const uint64_t seed = static_cast<uint64_t>(options_.seed());
    // Evaluation k uses its own block of env seeds, far from the training seeds.
    const uint64_t eval_seed_base = seed + 1'000'000'000ULL;

    CsvTable results(run_dir_ + "/results.csv", results_columns());
    std::unique_ptr<CsvTable> progress;
    MetricAccumulator metrics;
    std::vector<double> recent_returns;

    const bool tty = ::isatty(STDERR_FILENO);
    TrainResult out;
    int64_t eval_index = 0;
    auto run_eval = [&](int64_t step) {
        EvalResult e = evaluate(*agent_, *eval_env, static_cast<int>(options_.eval_episodes()),
                                eval_seed_base + eval_index * options_.eval_episodes());
        ++eval_index;
        results.add_row({static_cast<double>(step), e.return_mean, e.return_std, e.length_mean,
                         seconds_since(t0)});
        results.flush();
        if (tty) std::fprintf(stderr, "\r\033[K");
        logger_->info("eval @ {} steps: return {:.2f} ± {:.2f}, length {:.1f}", step, e.return_mean,
                      e.return_std, e.length_mean);
        out.last_eval = e;
    };

    train_env->reset(seed);
    run_eval(0);
    int64_t next_eval = options_.eval_every();
    int64_t next_log = options_.log_every();
    auto last_log_time = std::chrono::steady_clock::now();
    int64_t last_log_step = 0;
    double last_line = 0;
    const int64_t n_envs = options_.num_envs();
    int64_t step = 0;
    while (step < options_.steps()) {
        torch::Tensor actions =
            agent_->act(train_env->obs(), train_env->episode_start(), ActMode::kExplore);
        const StepBatch& batch = train_env->step(actions);
        agent_->observe(batch);
        step += n_envs;
        auto ep_len = batch.episode_length.accessor<int64_t, 1>();
        auto ep_ret = batch.episode_return.accessor<double, 1>();
        for (int64_t i = 0; i < n_envs; ++i)
            if (ep_len[i] > 0) recent_returns.push_back(ep_ret[i]);
        if (agent_->ready_to_update()) metrics.add(agent_->update());

        if (step >= next_log) {
            next_log += options_.log_every();
            const double dt = seconds_since(last_log_time);
            const double sps = dt > 0 ? (step - last_log_step) / dt : 0;
            last_log_time = std::chrono::steady_clock::now();
            last_log_step = step;
            if (!progress) {
                std::vector<std::string> cols = {"time_step", "steps_per_s", "train_return_mean",
                                                 "train_episodes", "wall_time_s"};
                for (const auto& m : metrics.names) cols.push_back(m);
                progress = std::make_unique<CsvTable>(run_dir_ + "/progress.csv", cols);
            }
            double ret_mean = std::nan("");
            if (!recent_returns.empty()) {
                ret_mean = 0;
                for (double r : recent_returns) ret_mean += r;
                ret_mean /= recent_returns.size();
            }
            std::vector<double> row = {static_cast<double>(step), sps, ret_mean,
                                       static_cast<double>(recent_returns.size()),
                                       seconds_since(t0)};
            for (size_t i = 0; i + 5 < progress->columns().size(); ++i)
                row.push_back(metrics.mean(i));
            progress->add_row(row);
            progress->flush();
            recent_returns.clear();
            metrics.clear();
            const double eta = sps > 0 ? (options_.steps() - step) / sps : NAN;
            const double elapsed = seconds_since(t0);
            if (tty) {
                std::fprintf(stderr,
                             "\r\033[K%lld/%lld steps  %.0f steps/s  last eval %.1f  ETA %s",
                             static_cast<long long>(step), static_cast<long long>(options_.steps()),
                             sps, out.last_eval.return_mean, format_duration(eta).c_str());
                std::fflush(stderr);
            } else if (elapsed - last_line >= 30.0) {
                last_line = elapsed;
                logger_->info("{}/{} steps, {:.0f} steps/s, last eval {:.1f}, ETA {}", step,
                              options_.steps(), sps, out.last_eval.return_mean,
                              format_duration(eta));
            }
        }
        if (step >= next_eval) {
            next_eval += options_.eval_every();
            run_eval(step);
        }
    }
    if (tty) std::fprintf(stderr, "\r\033[K");
    out.steps = step;
    out.wall_time_s = seconds_since(t0);
    return out;
}

}  // namespace acerac
