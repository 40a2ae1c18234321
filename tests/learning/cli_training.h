// Runs `acerac train` as a user would (CLI, default per-env config file, Trainer, deterministic
// evaluations) and reads back results.csv, for the learning tests.
#pragma once

#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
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

// `acerac train --algo ALGO --env ENV --steps STEPS FLAGS` in a temporary run folder that is
// removed afterwards (the log is kept, and named in the failure message, if training fails).
inline TrainingRun train_with_cli(const std::string& algo, const std::string& env, int64_t steps,
                                  const std::string& flags) {
    namespace fs = std::filesystem;
    const fs::path run_dir = fs::temp_directory_path() / ("acerac_learn_" + algo + "_" + env + "_" +
                                                          std::to_string(::getpid()));
    const std::string log = run_dir.string() + ".log";
    fs::remove_all(run_dir);
    const std::string cmd = std::string(ACERAC_CLI) + " train --algo " + algo + " --env " + env +
                            " --steps " + std::to_string(steps) + " " + flags + " --run-dir " +
                            run_dir.string() + " > " + log + " 2>&1";
    const auto t0 = std::chrono::steady_clock::now();
    INFO("log: " << log);
    REQUIRE(std::system(cmd.c_str()) == 0);
    TrainingRun run;
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.evaluations = read_results((run_dir / "results.csv").string());
    fs::remove_all(run_dir);
    fs::remove(log);
    return run;
}

}  // namespace acerac::testing
