#include "acerac/core/run/checkpoint.h"

#include <torch/torch.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <stdexcept>

#include "acerac/core/archive/checkpoint_file.h"
#include "acerac/core/archive/state_archive.h"
#include "acerac/core/base/run_failure.h"
#include "acerac/core/base/stop_signals.h"
#include "acerac/core/run/run_files.h"

namespace acerac {

namespace {

torch::Tensor to_tensor(const std::vector<float>& v) { return torch::tensor(v, torch::kFloat32); }

std::vector<float> to_floats(const torch::Tensor& t) {
    auto c = t.to(torch::kFloat32).contiguous();
    return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

std::vector<double> to_doubles(const torch::Tensor& t) {
    auto c = t.to(torch::kFloat64).contiguous();
    return std::vector<double>(c.data_ptr<double>(), c.data_ptr<double>() + c.numel());
}

// Another run's checkpoint: reported as it is, not as a mismatch of this run's parts.
struct OtherRun : std::runtime_error {
    using std::runtime_error::runtime_error;
};

void write_tracker(TensorArchive& ar, const EpisodeTrackerState& s) {
    ar.write("loop/train_smoothness", torch::tensor(s.smoothness_raw, torch::kFloat64));
    for (size_t i = 0; i < s.running_actions.size(); ++i)
        ar.write("loop/episode_actions" + std::to_string(i), to_tensor(s.running_actions[i]));
    std::vector<double> returns;
    std::vector<int64_t> lengths, terminated;
    for (const EndedEpisode& e : s.ended) {
        returns.push_back(e.episode_return);
        lengths.push_back(e.length);
        terminated.push_back(e.terminated ? 1 : 0);
    }
    ar.write("loop/ended_returns", torch::tensor(returns, torch::kFloat64));
    ar.write("loop/ended_lengths", torch::tensor(lengths, torch::kInt64));
    ar.write("loop/ended_terminated", torch::tensor(terminated, torch::kInt64));
}

EpisodeTrackerState read_tracker(const TensorArchive& ar, int num_envs) {
    EpisodeTrackerState s;
    torch::Tensor t;
    ar.read("loop/train_smoothness", t);
    s.smoothness_raw = to_doubles(t);
    for (int i = 0; i < num_envs; ++i) {
        torch::Tensor a;
        ar.read("loop/episode_actions" + std::to_string(i), a);
        s.running_actions.push_back(to_floats(a));
    }
    torch::Tensor r, l, term;
    if (ar.try_read("loop/ended_returns", r)) {  // older checkpoints lack them: none ended
        ar.read("loop/ended_lengths", l);
        ar.read("loop/ended_terminated", term);
        const std::vector<double> returns = to_doubles(r);
        if (l.numel() != r.numel() || term.numel() != r.numel()) {
            throw std::runtime_error("loop/ended_* have different lengths");
        }
        for (size_t k = 0; k < returns.size(); ++k) {
            s.ended.push_back({returns[k], l[k].item<int64_t>(), term[k].item<int64_t>() != 0});
        }
    }
    return s;
}

void write_table(TensorArchive& ar, const std::string& key, const CsvTableRecord& table) {
    ar.write(key + "_bytes", torch::tensor(table.bytes, torch::kInt64));
    ar.write(key + "_line_crcs", torch::tensor(table.line_crcs, torch::kInt64));
}

// False when the checkpoint predates the record.
bool read_table(const TensorArchive& ar, const std::string& key, CsvTableRecord& table) {
    torch::Tensor bytes, crcs;
    if (!ar.try_read(key + "_bytes", bytes)) return false;
    ar.read(key + "_line_crcs", crcs);
    if (bytes.scalar_type() != torch::kInt64 || bytes.numel() != 1 || bytes.item<int64_t>() < 0 ||
        crcs.scalar_type() != torch::kInt64 || crcs.dim() != 1) {
        throw std::runtime_error(key + "_bytes or _line_crcs is not a table record");
    }
    table.bytes = bytes.item<int64_t>();
    const torch::Tensor c = crcs.contiguous();
    table.line_crcs.assign(c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel());
    return true;
}

LoopCounters read_counters(const TensorArchive& ar) {
    torch::Tensor counters;
    ar.read("loop/counters", counters);
    if (counters.scalar_type() != torch::kInt64 || counters.numel() != 5) {
        throw std::runtime_error("loop/counters is not 5 integers");
    }
    auto c = counters.accessor<int64_t, 1>();
    return {c[0], c[1], c[2], c[3], c[4]};
}

// What to do when `path` is damaged: the previous checkpoint, if it is intact, is the way back.
std::string way_back(const std::string& path) {
    const std::string prev = previous_checkpoint_path(path);
    std::error_code ec;
    if (!std::filesystem::exists(prev, ec)) return "; no earlier checkpoint is kept";
    try {
        const std::string step = std::to_string(read_counters(load_checkpoint(prev)).step);
        return "; the last good checkpoint is " + prev + " (step " + step + "): copy it to " +
               path + " to continue from step " + step;
    } catch (const std::exception&) {
        return "; the earlier checkpoint " + prev + " is damaged too";
    }
}

// The file's archive; a damaged file's message names the way back.
TensorArchive read_checkpoint(const std::string& path) {
    try {
        return load_checkpoint(path);
    } catch (const std::runtime_error& e) {
        throw std::runtime_error(e.what() + way_back(path));
    }
}

// The checkpoint about to be replaced becomes the previous one (a hard link renamed over it, or a
// copy where the filesystem has no links): at every moment both names hold a complete file.
void keep_previous(const std::string& path) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) return;
    const std::string prev = previous_checkpoint_path(path), tmp = prev + ".tmp";
    std::remove(tmp.c_str());
    if (::link(path.c_str(), tmp.c_str()) != 0) {
        write_file_atomic(prev, read_file(path));
        return;
    }
    if (std::rename(tmp.c_str(), prev.c_str()) != 0) {
        const int err = errno;
        std::remove(tmp.c_str());
        throw RunFailure("cannot write " + prev + ": " + std::strerror(err));
    }
}

}  // namespace

void check_resumable(const std::string& run_dir) {
    const std::string checkpoint = Checkpoint::path_in(run_dir);
    std::error_code ec;
    if (std::filesystem::exists(std::filesystem::symlink_status(checkpoint, ec))) {
        (void)read_checkpoint(checkpoint);
    }
    // results.csv and progress.csv are checked against the checkpoint's record when the run
    // resumes, before it writes anything (docs/training.md#resume-checks).
}

Checkpoint::Checkpoint(std::string path, std::string algo, std::string env)
    : path_(std::move(path)), algo_(std::move(algo)), env_(std::move(env)) {}

std::string Checkpoint::path_in(const std::string& run_dir) {
    return run_dir + "/" + kCheckpointFile;
}

bool Checkpoint::exists() const { return std::filesystem::exists(path_); }

void Checkpoint::save(const CheckpointParts& p) const {
    TensorArchive ar;
    ar.write("meta/algo", algo_);
    ar.write("meta/env", env_);
    const LoopCounters& c = p.counters;
    ar.write("loop/counters",
             torch::tensor({c.step, c.eval_index, c.next_eval, c.next_log, c.next_checkpoint}));
    ar.write("loop/wall_time_s", torch::tensor(p.wall_time_s, torch::kFloat64));
    if (p.global_rng) ar.write("loop/torch_rng", at::detail::getDefaultCPUGenerator().get_state());
    if (p.episodes) write_tracker(ar, p.episodes->state());
    write_table(ar, "loop/results", p.results);
    write_table(ar, "loop/progress", p.progress);
    auto write_part = [&ar](const char* key, const auto* part) {
        if (!part) return;
        TensorArchive sub;
        part->save(sub);
        ar.write(key, sub);
    };
    write_part("train_env", p.train_env);
    write_part("eval_env", p.eval_env);
    try {
        write_part("agent", p.agent);
    } catch (const RunFailure& e) {  // a non-finite parameter (StateArchive::module)
        throw RunFailure("checkpoint at step " + std::to_string(c.step) + " not written: " +
                         e.what() + "; the run stops, the previous checkpoint is kept");
    }
    AtomicFile file(path_, path_ + ".tmp");
    ar.save_to([&](const void* data, size_t size) {
        check_stop_now();  // a stop that cannot wait leaves the last checkpoint as it is
        file.write(data, size);
    });
    keep_previous(path_);
    file.commit();
}

void Checkpoint::load(CheckpointParts& p) const {
    // Damaged, truncated or too big for memory: one line, naming the previous checkpoint.
    const TensorArchive ar = read_checkpoint(path_);
    try {
        std::string algo, env;
        ar.read("meta/algo", algo);
        ar.read("meta/env", env);
        if (algo != algo_ || env != env_) {
            throw OtherRun("checkpoint " + path_ + " is for --algo " + algo + " --env " + env +
                           ", not " + algo_ + " on " + env_);
        }
        p.counters = read_counters(ar);
        torch::Tensor wall;
        p.wall_time_s = ar.try_read("loop/wall_time_s", wall) && wall.numel() == 1
                            ? wall.to(torch::kFloat64).item<double>()
                            : std::nan("");
        // Only a clock reading, not worth failing a resume for: a bad one counts as absent.
        if (!(std::isfinite(p.wall_time_s) && p.wall_time_s >= 0)) p.wall_time_s = std::nan("");
        if (p.global_rng) {
            at::Generator global = at::detail::getDefaultCPUGenerator();  // a shared handle
            StateArchive::reader(ar).generator("loop/torch_rng", global);
        }
        if (p.episodes) p.episodes->set_state(read_tracker(ar, p.episodes->num_envs()));
        p.tables_recorded = read_table(ar, "loop/results", p.results) &&
                            read_table(ar, "loop/progress", p.progress);
        auto read_part = [&ar](const char* key, auto* part) {
            if (!part) return;
            TensorArchive sub;
            ar.read(key, sub);
            try {
                part->load(sub);
            } catch (const DamagedValue& e) {  // named from the file's root
                throw DamagedValue(std::string(key) + "/" + e.what());
            }
        };
        read_part("train_env", p.train_env);
        read_part("eval_env", p.eval_env);
        read_part("agent", p.agent);
    } catch (const OtherRun&) {
        throw;
    } catch (const DamagedValue& e) {
        throw std::runtime_error("corrupt or truncated checkpoint " + path_ + ": " + e.what() +
                                 way_back(path_));
    } catch (const c10::Error& e) {
        throw std::runtime_error("checkpoint " + path_ +
                                 " does not match this run: " + e.what_without_backtrace());
    } catch (const std::exception& e) {
        throw std::runtime_error("checkpoint " + path_ + " does not match this run: " + e.what());
    }
}

}  // namespace acerac
