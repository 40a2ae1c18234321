// ACERAC learns Pendulum through the real `acerac train` path (CLI, per-env config file, Trainer,
// deterministic evaluation), inside a CI budget.
//
// Why the first Pendulum config did not learn (progress.csv metrics of `acerac train`): with raw
// rewards (down to -16 per step, V down to about -800) the tanh critic, whose output Adam moves by
// about lr per hidden unit per step, lagged far behind the returns: mean TD about -15 throughout.
// Every dⁿ was therefore strongly negative, and the actor direction (1/L) Σ dⁿ ∇θ ln φ then
// pushes A(s) away from all replayed actions. The means left the action box (|A| ~ 19, 99 %
// outside [-1, 1]; a bound penalty of 1e-3 is negligible next to such dⁿ), the clipped actions
// became a constant torque (returns worse than random, about -1450), and the density ratios
// collapsed (ln ρ ~ -800, ψ ~ 0.03), so nothing could recover. Sign conventions, the truncation
// bootstrap, the predecessor estimate, the learning start and the window batch were checked and
// are right. The Pendulum config now scales rewards by 0.1 (--reward-scale, default 1) and uses
// the authors' later bound-penalty 0.1; see experiments/configs/acerac/Pendulum.ini.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Rows of results.csv as (time_step, eval_return_mean).
std::vector<std::pair<double, double>> read_results(const std::string& path) {
    std::ifstream in(path);
    REQUIRE(in.good());
    std::string line;
    std::getline(in, line);  // header: time_step,eval_return_mean,...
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

}  // namespace

TEST_CASE("ACERAC learns Pendulum with acerac train and the Pendulum config", "[acerac][learn]") {
    // A random policy scores about -1200, a swing-up policy -150..-250. Seeds 0 and 2 reached
    // about -150 after 9-12k steps; the initial policy scores -1171 with this seed.
    const int64_t steps = 12000;
    const fs::path run_dir =
        fs::temp_directory_path() / ("acerac_learn_pendulum_" + std::to_string(::getpid()));
    fs::remove_all(run_dir);
    const std::string cmd =
        std::string(ACERAC_CLI) + " train --algo acerac --env Pendulum --seed 0 --steps " +
        std::to_string(steps) + " --eval-every 3000 --eval-episodes 10 --checkpoint-every 0" +
        " --run-dir " + run_dir.string() + " > " + run_dir.string() + ".log 2>&1";
    const auto t0 = std::chrono::steady_clock::now();
    REQUIRE(std::system(cmd.c_str()) == 0);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const auto rows = read_results((run_dir / "results.csv").string());
    REQUIRE(rows.size() == 5);  // evaluations at 0, 3k, 6k, 9k, 12k
    for (const auto& [step, ret] : rows) WARN("Pendulum eval @ " << step << ": " << ret);
    WARN("Pendulum: " << steps << " steps in " << seconds << " s");
    CHECK(rows.front().second < -700);  // it starts as bad as random: learning did the work
    CHECK(rows.back().first == steps);
    CHECK(rows.back().second > -400);
    fs::remove_all(run_dir);
    fs::remove(run_dir.string() + ".log");
}
