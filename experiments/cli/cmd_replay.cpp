// acerac replay: reset an env to given joint positions and apply recorded actions, step by step.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "acerac/core/env_registry.h"
#include "acerac/core/run_files.h"
#include "acerac/core/strings.h"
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

// Rows of actions from a CSV with columns a_0..a_{d-1} (others ignored; rows with an empty action
// cell skipped, so recordings whose row 0 is the reset observation can be passed as they are).
std::vector<std::vector<double>> read_actions(const std::string& path, int act_dim) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("--actions: cannot read '" + path + "'");
    std::string line;
    if (!std::getline(in, line)) throw std::runtime_error("--actions: '" + path + "' is empty");
    std::vector<std::string> header = split(trim(line), ',');
    std::vector<int> cols;
    for (int j = 0; j < act_dim; ++j) {
        const std::string want = "a_" + std::to_string(j);
        int found = -1;
        for (size_t c = 0; c < header.size(); ++c)
            if (trim(header[c]) == want) found = static_cast<int>(c);
        if (found < 0) {
            throw std::runtime_error("--actions: '" + path + "' has no column " + want);
        }
        cols.push_back(found);
    }
    std::vector<std::vector<double>> rows;
    int line_no = 1;
    while (std::getline(in, line)) {
        ++line_no;
        if (trim(line).empty()) continue;
        std::vector<std::string> cells = split(trim(line), ',');
        std::vector<double> a;
        bool empty = false;
        for (int c : cols) {
            if (c >= static_cast<int>(cells.size()) || trim(cells[c]).empty()) {
                empty = true;
                break;
            }
            a.push_back(parse_double(cells[c], path + " line " + std::to_string(line_no)));
        }
        if (!empty) rows.push_back(std::move(a));
    }
    return rows;
}

void run_replay(const ReplayArgs& args) {
    if (args.time_scale < 1) {
        throw std::invalid_argument("--time-scale must be >= 1 (got " +
                                    std::to_string(args.time_scale) + ")");
    }
    EnvOptions options;
    options.time_scale = static_cast<int>(args.time_scale);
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
