// Runs `acerac train` as a user would (CLI, default per-env config file, Trainer, deterministic
// evaluations) and reads back results.csv, for the learning tests.
#pragma once

#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace acerac::testing {

struct TrainingRun {
    std::vector<std::pair<double, double>> evaluations;  // (time_step, eval_return_mean)
    double seconds = 0;                                  // wall time of the whole run
};

// Rows of results.csv as (time_step, eval_return_mean).
inline std::vector<std::pair<double, double>> read_results(const std::string& path) {
    std::ifstream in(path);
    REQUIRE(in.good());
    std::string line;
    std::getline(in, line);
    REQUIRE(line.rfind("time_step,eval_return_mean", 0) == 0);
    std::vector<std::pair<double, double>> rows;
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::string step, ret;
        std::getline(ss, step, ',');
        std::getline(ss, ret, ',');
        rows.emplace_back(std::stod(step), std::stod(ret));
    }
    return rows;
}

// `acerac train --algo ALGO --env ENV --steps STEPS FLAGS --seed S` for each seed, run
// concurrently, one update thread and one BLAS thread each (the learning checks rest on several
// seeds, not on one lucky one), each in a temporary run folder that is removed afterwards (its log
// is kept, and named in the failure message, if training fails).
inline std::vector<TrainingRun> train_seeds_with_cli(const std::string& algo,
                                                     const std::string& env, int64_t steps,
                                                     const std::string& flags,
                                                     const std::vector<int>& seeds) {
    namespace fs = std::filesystem;
    std::vector<std::string> dirs, logs, commands;
    for (int seed : seeds) {
        const std::string tag =
            algo + "_" + env + "_" + std::to_string(::getpid()) + "_seed" + std::to_string(seed);
        dirs.push_back((fs::temp_directory_path() / ("acerac_learn_" + tag)).string());
        logs.push_back(dirs.back() + ".log");
        fs::remove_all(dirs.back());
        commands.push_back("OPENBLAS_NUM_THREADS=1 " + std::string(ACERAC_CLI) + " train --algo " +
                           algo + " --env " + env + " --steps " + std::to_string(steps) + " " +
                           flags + " --seed " + std::to_string(seed) +
                           " --update-threads 1 --run-dir " + dirs.back() + " > " + logs.back() +
                           " 2>&1");
    }
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::future<int>> exits;
    for (const auto& cmd : commands)
        exits.push_back(std::async(std::launch::async, [cmd] { return std::system(cmd.c_str()); }));
    std::vector<TrainingRun> runs;
    for (size_t i = 0; i < seeds.size(); ++i) {
        INFO("seed " << seeds[i] << ", log: " << logs[i]);
        REQUIRE(exits[i].get() == 0);
        TrainingRun run;
        run.evaluations = read_results(dirs[i] + "/results.csv");
        run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        fs::remove_all(dirs[i]);
        fs::remove(logs[i]);
        runs.push_back(std::move(run));
    }
    return runs;
}

// The median of values (the middle one of an odd count).
inline double median(std::vector<double> values) {
    REQUIRE(!values.empty());
    std::sort(values.begin(), values.end());
    const size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// " step:return" for every evaluation of a run, for the learning checks' warnings.
inline std::string format_curve(const std::vector<std::pair<double, double>>& evaluations) {
    std::ostringstream curve;
    for (const auto& [step, ret] : evaluations) curve << " " << step << ":" << ret;
    return curve.str();
}

// The Pendulum check every agent passes: `acerac train` with the agent's configs/Pendulum.ini on
// seeds 0, 1, 2; each run starts as bad as random (so learning did the work), and the median of
// the last evaluations (10 deterministic episodes) beats `threshold`. `extra_flags` select a
// variant (e.g. "--kl-mode penalty").
inline void check_learns_pendulum(const std::string& algo, int64_t steps, int64_t eval_every,
                                  double threshold, const std::string& extra_flags = "") {
    const auto runs =
        train_seeds_with_cli(algo, "Pendulum", steps,
                             "--eval-every " + std::to_string(eval_every) +
                                 " --eval-episodes 10 --checkpoint-every 0 " + extra_flags,
                             {0, 1, 2});
    std::vector<double> finals;
    for (size_t seed = 0; seed < runs.size(); ++seed) {
        WARN(algo << " Pendulum seed " << seed << ":" << format_curve(runs[seed].evaluations));
        REQUIRE(runs[seed].evaluations.back().first == steps);
        CHECK(runs[seed].evaluations.front().second < -700);
        finals.push_back(runs[seed].evaluations.back().second);
    }
    WARN(algo << " Pendulum: median final " << median(finals) << " (threshold " << threshold
              << "), " << steps << " steps, " << runs.back().seconds << " s for 3 seeds");
    CHECK(median(finals) > threshold);
}

// A Hopper policy that stands for the 1000 steps of an episode scores up to about 1020: the alive
// bonus (+1 per step) plus a little drift (seen while agents stood: SAC 777-923, ACER 900-1022).
// Beating 1100 takes forward progress.
inline constexpr double kHopperMovingThreshold = 1100;

// The Hopper check of the [.slow] runs: `acerac train` with the agent's configs/Hopper.ini (plus
// extra_flags) on seeds 0 and 1 side by side, 5 deterministic episodes every 10k steps. On each
// seed the mean of the last three evaluations must beat kHopperMovingThreshold. Three, not one:
// single evaluations of one policy swing by +-700 on Hopper.
inline void check_learns_hopper(const std::string& algo, int64_t steps,
                                const std::string& extra_flags = "") {
    const auto runs = train_seeds_with_cli(
        algo, "Hopper", steps, "--eval-every 10000 --checkpoint-every 0 " + extra_flags, {0, 1});
    for (size_t seed = 0; seed < runs.size(); ++seed) {
        const auto& evals = runs[seed].evaluations;
        WARN(algo << " Hopper seed " << seed << ":" << format_curve(evals));
        REQUIRE(evals.size() >= 3);
        REQUIRE(evals.back().first == steps);
        const double last3 =
            (evals.end()[-1].second + evals.end()[-2].second + evals.end()[-3].second) / 3;
        WARN(algo << " Hopper seed " << seed << ": mean of the last 3 evaluations " << last3
                  << " (threshold " << kHopperMovingThreshold << "), " << runs[seed].seconds
                  << " s");
        CHECK(last3 > kHopperMovingThreshold);
    }
}

}  // namespace acerac::testing
