// acerac replay: reset an env to given joint positions and apply recorded actions, step by step.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "acerac/core/base/csv_reader.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/run_files.h"
#include "acerac/core/run/time_scale.h"
#include "experiments/cli/commands.h"

namespace acerac::cli {

namespace {

struct ReplayArgs {
    std::string env;
    std::string qpos;
    std::string actions;
    int64_t time_scale = 1;
    std::string out;
};

// Rows of actions from a CSV with columns a_0..a_{d-1} (others ignored). A row whose action cells
// are all empty is skipped, so recordings whose row 0 is the reset observation can be passed as
// they are; anything else must be finite numbers.
std::vector<std::vector<double>> read_actions(const std::string& path, int act_dim) {
    CsvData data;
    try {
        data = read_csv(path);
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(std::string("--actions: ") + e.what());
    }
    std::vector<size_t> cols;
    for (int j = 0; j < act_dim; ++j) {
        const std::string want = "a_" + std::to_string(j);
        const int found = data.column(want);
        if (found < 0) {
            throw std::runtime_error("--actions: '" + path + "' has no column " + want);
        }
        cols.push_back(static_cast<size_t>(found));
    }
    std::vector<std::vector<double>> rows;
    for (size_t r = 0; r < data.rows.size(); ++r) {
        bool all_empty = true;
        for (size_t c : cols) all_empty = all_empty && data.rows[r][c].empty();
        if (all_empty) continue;
        std::vector<double> a;
        for (size_t c : cols) a.push_back(data.number(r, c, CsvNumber::kFinite));
        rows.push_back(std::move(a));
    }
    return rows;
}

void run_replay(const ReplayArgs& args) {
    EnvOptions options;
    options.time_scale = checked_time_scale(args.time_scale);
    auto env = env_registry().make(args.env, options);
    const EnvSpec& spec = env->spec();
    std::vector<double> qpos;
    for (const auto& cell : split(args.qpos, ',')) qpos.push_back(parse_double(cell, "--qpos"));
    const auto actions = read_actions(args.actions, spec.act_dim);

    std::vector<float> obs(spec.obs_dim);
    if (!env->reset_to_joint_positions(qpos, obs.data())) {
        throw std::invalid_argument("env " + spec.name + " cannot be reset to joint positions");
    }
    std::vector<std::string> header = {"step", "reward", "terminated", "truncated"};
    for (const auto& t : spec.reward_terms) header.push_back(t);
    for (int k = 0; k < spec.obs_dim; ++k) header.push_back("obs_" + std::to_string(k));
    std::ostringstream csv;
    csv << join(header, ",") << "\n";
    auto write_row = [&](int step, const std::string& prefix) {
        csv << step << "," << prefix;
        for (int k = 0; k < spec.obs_dim; ++k) csv << "," << format_double(obs[k]);
        csv << "\n";
    };
    // Row 0: the reset observation; reward and terms left empty.
    write_row(0, std::string(",0,0") + std::string(spec.reward_terms.size(), ','));
    std::vector<double> terms(spec.reward_terms.size());
    int step = 0;
    for (const auto& a : actions) {
        StepOutcome out = env->step(a.data(), obs.data(), terms.data());
        ++step;
        std::string prefix = format_double(out.reward) + "," + (out.terminated ? "1" : "0") + "," +
                             (out.truncated ? "1" : "0");
        for (double t : terms) prefix += "," + format_double(t);
        write_row(step, prefix);
        if (out.terminated || out.truncated) break;
    }
    if (args.out.empty())
        std::fputs(csv.str().c_str(), stdout);
    else
        write_file_atomic(args.out, csv.str());
    std::fprintf(stderr, "%s: replayed %d of %zu actions\n", spec.name.c_str(), step,
                 actions.size());
}

}  // namespace

void add_replay_command(CLI::App& app) {
    auto args = std::make_shared<ReplayArgs>();
    auto* cmd = app.add_subcommand(
        "replay",
        "reset an env to joint positions, apply recorded actions (columns a_0..), write each step");
    cmd->add_option("--env", args->env, "environment name")->required();
    cmd->add_option("--qpos", args->qpos,
                    "ordered joint positions q1,q2,... (radians; use --qpos=... for negatives)")
        ->required();
    cmd->add_option("--actions", args->actions, "CSV with action columns a_0..a_{d-1}")->required();
    cmd->add_option("--time-scale", args->time_scale, "time-step refinement K >= 1")
        ->capture_default_str();
    cmd->add_option("--out", args->out, "CSV to write (default: stdout)");
    cmd->callback([args] { run_replay(*args); });
}

}  // namespace acerac::cli
