// Shared by the robustness tests: temporary folders, files, and a real checkpoint to corrupt
// (docs/checkpoints.md#format), with helpers that change it past its checksum.
#pragma once

#include <fcntl.h>
#include <torch/torch.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/base/config_file.h"
#include "acerac/core/env/vec_env.h"
#include "acerac/core/run/checkpoint.h"
#include "acerac/core/run/run_config.h"
#include "acerac/core/run/trainer.h"
#include "experiments/cli/commands.h"
#include "experiments/cli/option_flags.h"

namespace robust_test {

struct TempDir {
    std::string path;
    TempDir() {
        char tmpl[] = "/tmp/acerac_robust_XXXXXX";
        const char* p = ::mkdtemp(tmpl);
        if (!p) throw std::runtime_error("mkdtemp failed");
        path = p;
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
};

inline void write(const std::string& path, const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
}

inline std::string slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

// An agent and the training envs of a small run, as the trainer builds and checkpoints them.
struct SmallRun {
    std::unique_ptr<acerac::Agent> agent;
    std::unique_ptr<acerac::VecEnv> env;
    std::string algo, env_name;

    SmallRun(const std::string& algo_name, const std::string& env_name_, int steps)
        : algo(algo_name), env_name(env_name_) {
        acerac::TrainOptions options;
        auto factory = acerac::agent_registry().get(algo).make_factory();
        // Small networks: small files, so the fuzz cases try many inputs.
        const std::string config =
            std::string("hidden = 16,16\n") +
            (algo == "ppo" ? "horizon = 64\n" : "buffer-size = 500\nlearning-starts = 20\n");
        acerac::apply_config_files({acerac::parse_config(config, "small.ini")}, options, *factory);
        env = acerac::make_vec_env(env_name, {}, 1, 1);
        agent = factory->make(acerac::AgentContext{env->spec(), 1, 7, 1});
        env->reset(7);
        for (int t = 0; t < steps; ++t) {
            torch::Tensor a =
                agent->act(env->obs(), env->episode_start(), acerac::ActMode::kExplore);
            agent->observe(env->step(a));
            if (agent->ready_to_update()) agent->update();
        }
    }

    // The checkpoint file the trainer writes for this run (acerac/core/run/checkpoint.h),
    // with no clock reading and no global generator in it, so the same run always gives the same
    // bytes (the fuzz cases mutate it and must be repeatable).
    std::string checkpoint() const {
        TempDir dir;
        const std::string path = dir.path + "/checkpoint.pt";
        acerac::CheckpointParts parts;
        parts.counters = {100, 1, 200, 110, 300};
        parts.wall_time_s = 0;
        parts.agent = agent.get();
        parts.train_env = env.get();
        parts.global_rng = false;
        acerac::Checkpoint(path, algo, env_name).save(parts);
        return slurp(path);
    }

    // Loads the checkpoint file at `path` into this run's agent and envs, as --resume does.
    void load(const std::string& path) {
        acerac::CheckpointParts parts;
        parts.agent = agent.get();
        parts.train_env = env.get();
        parts.global_rng = false;
        acerac::Checkpoint(path, algo, env_name).load(parts);
    }
};

inline std::string sample_checkpoint() {
    static const std::string bytes = SmallRun("sac", "Pendulum", 40).checkpoint();
    return bytes;
}

inline uint64_t get64(const std::string& s, size_t at) {
    uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(s[at + i]);
    return v;
}
inline void put32(std::string& s, size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) s[at + i] = static_cast<char>((v >> (8 * i)) & 0xFF);
}

// The checkpoint's JSON header (docs/checkpoints.md#format).
inline std::string header_of(const std::string& file) { return file.substr(8, get64(file, 0)); }

// The file with its trailing CRC-32 recomputed, so a change reaches the parser past the checksum.
inline std::string resealed(std::string file) {
    if (file.size() >= 4)
        put32(file, file.size() - 4, acerac::crc32_of(file.data(), file.size() - 4));
    return file;
}

// The file with another header (its length updated, the data kept, the checksum resealed).
inline std::string with_header(const std::string& file, const std::string& header) {
    std::string out(8, '\0');
    for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((header.size() >> (8 * i)) & 0xFF);
    return resealed(out + header + file.substr(8 + get64(file, 0)));
}

// `text` with its first `from` replaced by `to` (throws when `from` is absent).
inline std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const size_t at = text.find(from);
    if (at == std::string::npos) throw std::runtime_error("no '" + from + "' in the text");
    return text.replace(at, from.size(), to);
}

struct Outcome {
    int exit_code = 0;
    std::vector<std::string> errors;  // stderr lines other than warnings
};

// Runs `acerac ARGS...` in this process with stderr caught in a file and stdout discarded.
inline Outcome run_cli(const std::vector<std::string>& args, const std::string& scratch) {
    std::vector<std::string> storage{"acerac"};
    storage.insert(storage.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : storage) argv.push_back(a.data());
    std::fflush(stdout);
    std::fflush(stderr);
    const int saved_out = dup(1), saved_err = dup(2);
    const int err = open(scratch.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int null = open("/dev/null", O_WRONLY);
    dup2(err, 2);
    dup2(null, 1);
    Outcome o;
    o.exit_code = acerac::cli::run_command_line(static_cast<int>(argv.size()), argv.data());
    std::fflush(stdout);
    std::fflush(stderr);
    dup2(saved_out, 1);
    dup2(saved_err, 2);
    for (int fd : {saved_out, saved_err, err, null}) close(fd);
    std::ifstream in(scratch);
    for (std::string line; std::getline(in, line);)
        if (line.rfind("warning: ", 0) != 0) o.errors.push_back(line);
    return o;
}

}  // namespace robust_test
