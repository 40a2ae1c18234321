#include "acerac/core/training/checkpoint.h"

#include <torch/torch.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <stdexcept>

#include "acerac/core/checkpoint_file.h"
#include "acerac/core/run_failure.h"
#include "acerac/core/run_files.h"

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

void write_tracker(torch::serialize::OutputArchive& ar, const EpisodeTrackerState& s) {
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

EpisodeTrackerState read_tracker(torch::serialize::InputArchive& ar, int num_envs) {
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
        for (size_t k = 0; k < returns.size(); ++k) {
            s.ended.push_back({returns[k], l[k].item<int64_t>(), term[k].item<int64_t>() != 0});
        }
    }
    return s;
}

}  // namespace

Checkpoint::Checkpoint(std::string path, std::string algo, std::string env)
    : path_(std::move(path)), algo_(std::move(algo)), env_(std::move(env)) {}

std::string Checkpoint::path_in(const std::string& run_dir) {
    return run_dir + "/" + kCheckpointFile;
}

bool Checkpoint::exists() const { return std::filesystem::exists(path_); }

void Checkpoint::save(const CheckpointParts& p) const {
    torch::serialize::OutputArchive ar;
    ar.write("meta/algo", c10::IValue(algo_));
    ar.write("meta/env", c10::IValue(env_));
    const LoopCounters& c = p.counters;
    ar.write("loop/counters",
             torch::tensor({c.step, c.eval_index, c.next_eval, c.next_log, c.next_checkpoint}));
    ar.write("loop/wall_time_s", torch::tensor(p.wall_time_s, torch::kFloat64));
    if (p.global_rng) ar.write("loop/torch_rng", at::detail::getDefaultCPUGenerator().get_state());
    if (p.episodes) write_tracker(ar, p.episodes->state());
    auto write_part = [&ar](const char* key, const auto* part) {
        if (!part) return;
        torch::serialize::OutputArchive sub;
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
    // Torch's own file writer neither syncs nor says why a write failed: the bytes go through an
    // AtomicFile instead. The first failed write is kept and thrown once torch is done (an
    // exception must not cross torch's zip writer).
    AtomicFile file(path_, path_ + ".tmp");
    std::exception_ptr failed;
    ar.save_to([&](const void* data, size_t size) -> size_t {
        if (!failed) {
            try {
                file.write(data, size);
            } catch (...) {
                failed = std::current_exception();
            }
        }
        return size;
    });
    if (failed) std::rethrow_exception(failed);
    file.commit();
}

void Checkpoint::load(CheckpointParts& p) const {
    torch::serialize::InputArchive ar;
    load_checkpoint(ar, path_);  // corrupt, truncated or too big for memory: one line
    try {
        c10::IValue algo, env;
        ar.read("meta/algo", algo);
        ar.read("meta/env", env);
        if (algo.toStringRef() != algo_ || env.toStringRef() != env_) {
            throw OtherRun("checkpoint " + path_ + " is for --algo " + algo.toStringRef() +
                           " --env " + env.toStringRef() + ", not " + algo_ + " on " + env_);
        }
        torch::Tensor counters;
        ar.read("loop/counters", counters);
        if (counters.numel() != 5) throw std::runtime_error("loop/counters has the wrong size");
        auto c = counters.accessor<int64_t, 1>();
        p.counters = {c[0], c[1], c[2], c[3], c[4]};
        torch::Tensor wall;
        p.wall_time_s = ar.try_read("loop/wall_time_s", wall) ? wall.item<double>() : std::nan("");
        // Only a clock reading, not worth failing a resume for: a bad one counts as absent.
        if (!(std::isfinite(p.wall_time_s) && p.wall_time_s >= 0)) p.wall_time_s = std::nan("");
        if (p.global_rng) {
            torch::Tensor rng;
            ar.read("loop/torch_rng", rng);
            at::Generator global = at::detail::getDefaultCPUGenerator();  // a shared handle
            global.set_state(rng);
        }
        if (p.episodes) p.episodes->set_state(read_tracker(ar, p.episodes->num_envs()));
        auto read_part = [&ar](const char* key, auto* part) {
            if (!part) return;
            torch::serialize::InputArchive sub;
            ar.read(key, sub);
            part->load(sub);
        };
        read_part("train_env", p.train_env);
        read_part("eval_env", p.eval_env);
        read_part("agent", p.agent);
    } catch (const OtherRun&) {
        throw;
    } catch (const c10::Error& e) {
        throw std::runtime_error("checkpoint " + path_ +
                                 " does not match this run: " + e.what_without_backtrace());
    } catch (const std::exception& e) {
        throw std::runtime_error("checkpoint " + path_ + " does not match this run: " + e.what());
    }
}

}  // namespace acerac
