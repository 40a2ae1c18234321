// acerac train: build env and agent from flags/config, run the training loop, write the run folder.
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "acerac/core/agent/agent.h"
#include "acerac/core/base/install_dirs.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/checkpoint.h"
#include "acerac/core/run/run_files.h"
#include "acerac/core/run/run_lock.h"
#include "acerac/core/run/run_setup.h"
#include "acerac/core/run/time_scale.h"
#include "acerac/core/run/trainer.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"
#include "experiments/cli/recording.h"

namespace fs = std::filesystem;

namespace acerac::cli {

namespace {

struct TrainArgs {
    std::string resume;      // --resume DIR
    std::string config;      // --config, if given
    std::string config_set;  // --config-set: configs/<set>/<Env>.ini instead of configs/<Env>.ini
    std::string algo;
    std::string env;
    std::string run_dir;
    bool dry_run = false;       // --dry-run: validate and build, then stop before writing anything
    bool print_config = false;  // --print-config: --dry-run, then the resolved config.ini on stdout
    TrainOptions options;
    std::unique_ptr<AgentFactory> factory;
};

std::string timestamp() {
    std::time_t t = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", std::localtime(&t));
    return buf;
}

// The comment lines config.ini starts with.
std::string config_header(const RunSetup& setup) {
    return "# acerac train: the resolved configuration of this run.\n"
           "# Repeat it with: acerac train --config config.ini --run-dir DIR\n"
           "# Per-env defaults read: " +
           (setup.defaults_path().empty() ? std::string("none") : setup.defaults_path()) + "\n";
}

}  // namespace

void bind_options(CLI::App* app, TrainOptions& options, AgentFactory& factory) {
    CliBinder train_binder(app, "Training loop");
    visit_options(options, train_binder);
    CliBinder algo_binder(app, "Algorithm options");
    factory.visit(algo_binder);
}

namespace {

// --record-every N: after each evaluation at a multiple of N steps, videos/step<S>.mp4 of one
// deterministic episode seeded as the evaluation's first, on a fresh env (results do not change;
// a Bullet env's reset depends on its history, so it can differ slightly from the evaluated one).
// A video that cannot be written is a warning: it must not end a long run.
std::function<void(Agent&, int64_t, uint64_t)> filming(const RunSetup& setup,
                                                       const std::string& run_dir,
                                                       std::shared_ptr<spdlog::logger> logger) {
    const std::string videos = run_dir + "/videos";
    fs::create_directories(videos);
    const EnvOptions env_options = setup.env_options();
    const std::string env = setup.env(), algo = setup.algo();
    const int64_t every = setup.options().record_every();
    return [=](Agent& agent, int64_t step, uint64_t seed) {
        if (step % every != 0) return;
        RecordingArgs recording;
        recording.record = videos + "/step" + std::to_string(step) + ".mp4";
        try {
            const auto spec = env_registry().make(env, env_options)->spec();
            auto recorder = make_recorder(recording, spec,
                                          env + "  " + algo + "  step " + std::to_string(step));
            film_policy(agent, env, env_options, 1, seed, *recorder);
            recorder->finish();
            logger->info("filmed {}", recording.record);
        } catch (const std::exception& e) {
            logger->warn("video {} not written: {}", recording.record, e.what());
        }
    };
}

// --resume DIR: its config.ini becomes the config and its lock is taken, before any work; false
// when the run is complete already.
bool open_resume(TrainArgs& args, std::unique_ptr<RunLock>& lock) {
    if (!args.config.empty())
        throw std::invalid_argument("--resume and --config exclude each other");
    // The run's config.ini already holds every value the set gave it.
    if (!args.config_set.empty())
        throw std::invalid_argument("--resume and --config-set exclude each other");
    if (!fs::exists(args.resume + "/config.ini")) {
        throw std::invalid_argument("--resume: '" + args.resume +
                                    "' is not a run folder (no config.ini)");
    }
    if (fs::exists(args.resume + "/DONE")) {
        std::fprintf(stderr, "%s: run already complete\n", args.resume.c_str());
        return false;
    }
    args.config = args.resume + "/config.ini";
    const ConfigFile config = read_config_file(args.config);
    for (const char* key : {"algo", "env"}) {
        if (config.value(key).empty()) {
            std::error_code ec;
            const bool empty = fs::file_size(args.config, ec) == 0 && !ec;
            throw std::invalid_argument("--resume: " + args.config + " names no " + key +
                                        (empty ? " (the file is empty)" : ""));
        }
    }
    lock = std::make_unique<RunLock>(args.resume);
    check_resumable(args.resume);  // a bad checkpoint or CSV row: one line, before the run
    return true;
}

// The options from the command line over the --config file over the per-env defaults, resolved
// by the core's RunSetup; deprecated keys in the files get one warning line each.
RunSetup resolve(TrainArgs& args, CLI::App* cmd) {
    RunSpec spec;
    spec.algo = args.algo;
    spec.env = args.env;
    spec.options = args.options;
    spec.algorithm = std::move(args.factory);
    spec.explicit_fields = explicit_fields(*cmd);
    spec.config_file = args.config;
    spec.config_set = args.config_set;
    RunSetup setup(std::move(spec));
    for (const std::string& warning : setup.warnings())
        std::fprintf(stderr, "warning: %s\n", warning.c_str());
    return setup;
}

// A new run folder (refused when it holds anything but a stale lock), locked, with config.ini.
std::string new_run_folder(const TrainArgs& args, RunSetup& setup, std::unique_ptr<RunLock>& lock) {
    std::string run_dir = args.run_dir;
    if (run_dir.empty()) {
        run_dir = "runs/" + setup.env() + "_" + setup.algo() + "_seed" +
                  std::to_string(setup.options().seed()) + "_" + timestamp();
    }
    auto used = [&] {
        for (const auto& entry : fs::directory_iterator(run_dir))
            if (entry.path().filename() != kRunLockFile) return true;
        return false;
    };
    auto refuse_used = [&] {
        throw std::invalid_argument("--run-dir '" + run_dir +
                                    "' exists and is not empty (continue it with --resume)");
    };
    if (fs::exists(run_dir) && used()) {
        RunLock::require_unused(run_dir);
        refuse_used();
    }
    fs::create_directories(run_dir);
    lock = std::make_unique<RunLock>(run_dir);
    // Another train may have started here between the check and the lock.
    if (used()) refuse_used();
    write_file_atomic(run_dir + "/config.ini", setup.config_ini(config_header(setup)));
    return run_dir;
}

std::shared_ptr<spdlog::logger> train_logger(const std::string& run_dir) {
    auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
    auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(run_dir + "/train.log");
    auto logger = std::make_shared<spdlog::logger>("train", spdlog::sinks_init_list{console, file});
    logger->set_pattern("[%Y-%m-%d %H:%M:%S] %v");
    // Every line reaches train.log at once: a killed run keeps its log up to the kill.
    logger->flush_on(spdlog::level::info);
    return logger;
}

void run_train(TrainArgs& args, CLI::App* cmd) {
    std::unique_ptr<RunLock> lock;  // one process per run folder, for the run's life
    if (!args.resume.empty() && !open_resume(args, lock)) return;  // complete already
    if (!args.run_dir.empty() && fs::exists(args.run_dir)) RunLock::require_unused(args.run_dir);
    RunSetup setup = resolve(args, cmd);
    auto agent = setup.make_agent();
    if (args.dry_run || args.print_config) {
        std::fprintf(stderr, "dry run: %s on %s is valid (per-env defaults: %s)\n",
                     setup.algo().c_str(), setup.env().c_str(),
                     setup.defaults_path().empty() ? "none" : setup.defaults_path().c_str());
        if (args.print_config) std::fputs(setup.config_ini(config_header(setup)).c_str(), stdout);
        return;
    }
    const std::string run_dir =
        args.resume.empty() ? new_run_folder(args, setup, lock) : args.resume;
    auto logger = train_logger(run_dir);
    TrainerSetup trainer =
        setup.trainer_setup(std::move(agent), run_dir, logger, !args.resume.empty());
    trainer.start_line = fmt::format("{} on {} (seed {}), {} steps → {}", setup.algo(), setup.env(),
                                     setup.options().seed(), setup.options().steps(), run_dir);
    if (setup.options().record_every() > 0)
        trainer.after_evaluation = filming(setup, run_dir, logger);
    TrainResult result = Trainer(std::move(trainer)).run();
    if (result.interrupted) {
        exit_code() = 128 + 2;
        return;
    }
    write_file_atomic(run_dir + "/DONE", std::to_string(result.steps) + "\n");
    logger->info("done: {} steps in {:.1f} s, final eval return {:.2f} ± {:.2f}", result.steps,
                 result.wall_time_s, result.last_eval.return_mean, result.last_eval.return_std);
    logger->info("results: {}/results.csv", run_dir);
    logger->info("plot: acerac plot {} (writes {}/learning_curves.png)", run_dir, run_dir);
    logger->flush();
}

}  // namespace

std::string scan_flag(int argc, char** argv, const std::string& name) {
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == name && i + 1 < argc) return argv[i + 1];
        if (a.rfind(name + "=", 0) == 0) return a.substr(name.size() + 1);
    }
    return "";
}

int& exit_code() {
    static int code = 0;
    return code;
}

std::map<std::string, std::string> renamed_options(TrainOptions& options, AgentFactory* factory) {
    RenameCollector collector;
    visit_options(options, collector);
    if (factory) factory->visit(collector);
    return collector.renames;
}

void add_train_command(CLI::App& app, const std::string& algo_from_argv) {
    auto args = std::make_shared<TrainArgs>();
    auto* cmd = app.add_subcommand(
        "train",
        "train an agent; writes config.ini, train.log, results.csv and progress.csv to the run "
        "folder.\nPass --algo A --help to see algorithm A's options.");
    // Required, but checked in run_train: a --config file may provide them.
    cmd->add_option("--algo", args->algo,
                    "algorithm (required): " + join(agent_registry().names(), ", "));
    cmd->add_option("--env", args->env, "environment (required; see `acerac envs`)");
    cmd->add_option("--resume", args->resume,
                    "continue the run in this folder from its last checkpoint (same config)")
        ->configurable(false);
    cmd->add_option("--run-dir", args->run_dir,
                    "output folder (default: runs/<env>_<algo>_seed<S>_<time>)")
        ->configurable(false);
    // Per-env defaults are data in the algorithm's folder, configs/<Env>.ini; a --config file
    // overrides them and command-line flags override both (see run_train).
    cmd->add_option("--config", args->config,
                    "INI/TOML file of options (default: the algorithm's configs/<Env>.ini if "
                    "present; a run's config.ini reproduces that run)")
        ->configurable(false);
    cmd->add_option("--config-set", args->config_set,
                    "read the algorithm's per-env defaults from configs/<SET>/<Env>.ini instead "
                    "of configs/<Env>.ini (a named variant's settings, e.g. rllib; see docs/)")
        ->configurable(false);
    cmd->add_flag("--dry-run", args->dry_run,
                  "check the options, env and algorithm, then exit without writing anything")
        ->configurable(false);
    cmd->add_flag("--print-config", args->print_config,
                  "as --dry-run, then print the run's resolved config.ini (per-env defaults, "
                  "--config, flags and --time-scale applied) on stdout")
        ->configurable(false);
    CliBinder train_binder(cmd, "Training loop");
    visit_options(args->options, train_binder);
    if (!algo_from_argv.empty() && agent_registry().contains(algo_from_argv)) {
        args->factory = agent_registry().get(algo_from_argv).make_factory();
        CliBinder algo_binder(cmd, "Algorithm options (" + algo_from_argv + ")");
        args->factory->visit(algo_binder);
    } else if (!algo_from_argv.empty()) {
        agent_registry().get(algo_from_argv);  // throws UnknownName naming the choices
    }
    cmd->callback([args, cmd] { run_train(*args, cmd); });
}

}  // namespace acerac::cli
