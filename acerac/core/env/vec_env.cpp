#include "acerac/core/env/vec_env.h"

#include <torch/torch.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "acerac/core/base/stop_signals.h"
#include "acerac/core/env/env_registry.h"

namespace acerac {

VecEnv::VecEnv(std::vector<std::unique_ptr<Env>> envs, int num_threads)
    : envs_(std::move(envs)), pool_(num_threads) {
    if (envs_.empty()) throw std::invalid_argument("VecEnv needs at least one env");
    const EnvSpec& s = spec();
    for (const auto& e : envs_) {
        if (e->spec().obs_dim != s.obs_dim || e->spec().act_dim != s.act_dim) {
            throw std::invalid_argument("VecEnv: envs have different specs");
        }
    }
    for (int j = 0; j < s.act_dim; ++j) {
        const double lo = s.action_low[j], hi = s.action_high[j];
        if (!std::isfinite(lo) || !std::isfinite(hi) || hi <= lo) {
            throw std::invalid_argument("VecEnv: env " + s.name + " has an unbounded action space");
        }
        scale_.push_back(0.5 * (hi - lo));
        offset_.push_back(0.5 * (hi + lo));
    }
    const long n = num_envs();
    auto f32 = torch::kFloat32;
    obs_ = torch::zeros({n, s.obs_dim}, f32);
    episode_start_ = torch::ones({n}, torch::kBool);
    batch_.obs = torch::zeros({n, s.obs_dim}, f32);
    batch_.action = torch::zeros({n, s.act_dim}, f32);
    batch_.reward = torch::zeros({n}, f32);
    batch_.next_obs = torch::zeros({n, s.obs_dim}, f32);
    batch_.terminated = torch::zeros({n}, torch::kBool);
    batch_.truncated = torch::zeros({n}, torch::kBool);
    batch_.episode_start = torch::zeros({n}, torch::kBool);
    batch_.reward_terms =
        torch::zeros({n, static_cast<long>(s.reward_terms.size())}, torch::kFloat64);
    batch_.episode_return = torch::zeros({n}, torch::kFloat64);
    batch_.episode_length = torch::zeros({n}, torch::kInt64);
    running_return_.assign(n, 0.0);
    running_length_.assign(n, 0);
    env_actions_.assign(n, std::vector<double>(s.act_dim));
}

void VecEnv::reset(uint64_t seed) {
    float* obs = obs_.data_ptr<float>();
    const int d = spec().obs_dim;
    pool_.parallel_for(num_envs(), [&](int i) {
        envs_[i]->reset(seed + static_cast<uint64_t>(i), obs + static_cast<long>(i) * d);
        running_return_[i] = 0.0;
        running_length_[i] = 0;
    });
    episode_start_.fill_(true);
}

const StepBatch& VecEnv::step(const torch::Tensor& actions) {
    const EnvSpec& s = spec();
    const long n = num_envs();
    if (actions.dim() != 2 || actions.size(0) != n || actions.size(1) != s.act_dim) {
        throw std::invalid_argument("VecEnv::step: actions must be [" + std::to_string(n) + ", " +
                                    std::to_string(s.act_dim) + "]");
    }
    batch_.action.copy_(actions);
    batch_.obs.copy_(obs_);
    batch_.episode_start.copy_(episode_start_);
    const float* act = batch_.action.data_ptr<float>();
    for (long k = 0; k < n * s.act_dim; ++k) {
        if (!std::isfinite(act[k])) {
            throw std::invalid_argument("VecEnv::step: non-finite action " +
                                        std::to_string(act[k]) + " for env " +
                                        std::to_string(k / s.act_dim));
        }
    }
    float* obs = obs_.data_ptr<float>();
    float* next_obs = batch_.next_obs.data_ptr<float>();
    float* reward = batch_.reward.data_ptr<float>();
    bool* terminated = batch_.terminated.data_ptr<bool>();
    bool* truncated = batch_.truncated.data_ptr<bool>();
    bool* start = episode_start_.data_ptr<bool>();
    double* terms = batch_.reward_terms.data_ptr<double>();
    double* ep_return = batch_.episode_return.data_ptr<double>();
    int64_t* ep_length = batch_.episode_length.data_ptr<int64_t>();
    const int od = s.obs_dim, ad = s.act_dim;
    const long nt = static_cast<long>(s.reward_terms.size());

    auto step_env = [&](int i) {
        std::vector<double>& a = env_actions_[i];
        for (int j = 0; j < ad; ++j) a[j] = to_env_action(j, act[i * ad + j]);
        float* nobs = next_obs + static_cast<long>(i) * od;
        StepOutcome out = envs_[i]->step(a.data(), nobs, nt ? terms + i * nt : nullptr);
        reward[i] = static_cast<float>(out.reward);
        terminated[i] = out.terminated;
        truncated[i] = out.truncated;
        running_return_[i] += out.reward;
        running_length_[i] += 1;
        float* cur = obs + static_cast<long>(i) * od;
        if (out.terminated || out.truncated) {
            ep_return[i] = running_return_[i];
            ep_length[i] = running_length_[i];
            running_return_[i] = 0.0;
            running_length_[i] = 0;
            envs_[i]->reset(std::nullopt, cur);  // continue env i's own generator
            start[i] = true;
        } else {
            ep_return[i] = 0.0;
            ep_length[i] = 0;
            std::copy(nobs, nobs + od, cur);
            start[i] = false;
        }
    };
    // Stepping envs one after another or on the threads gives the same results (each slot is
    // its own env); only the time differs. The first step and every 256th run serially to
    // measure an env step; the threads are used when the envs' serial time exceeds a hand-off.
    const bool threads = pool_.num_threads() > 1 && measured_ && (steps_ % 256 != 0) &&
                         step_ns_per_env_ * static_cast<double>(n) > kHandOffNs;
    last_on_threads_ = threads;
    if (threads) {
        pool_.parallel_for(static_cast<int>(n), step_env);
    } else {
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < static_cast<int>(n); ++i) step_env(i);
        const double ns =
            std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0)
                .count() /
            static_cast<double>(n);
        step_ns_per_env_ = measured_ ? 0.5 * (step_ns_per_env_ + ns) : ns;
        measured_ = true;
    }
    ++steps_;
    return batch_;
}

void VecEnv::save(TensorArchive& archive) const {
    archive.write("num_envs", torch::tensor(static_cast<int64_t>(num_envs())));
    archive.write("obs", obs_);
    archive.write("episode_start", episode_start_);
    archive.write("running_return", torch::tensor(running_return_, torch::kFloat64));
    archive.write("running_length", torch::tensor(std::vector<int64_t>(running_length_.begin(),
                                                                       running_length_.end())));
    // Every env's state bytes back to back, with their sizes: two records however many envs, so
    // saving is linear in their number (docs/checkpoints.md#format).
    std::string states;
    std::vector<int64_t> sizes(envs_.size());
    for (int i = 0; i < num_envs(); ++i) {
        if (i % 1024 == 0) check_stop_now();
        std::string bytes;
        if (!envs_[i]->save_state(bytes)) {
            throw std::runtime_error("env " + spec().name + " cannot save its state");
        }
        sizes[i] = static_cast<int64_t>(bytes.size());
        states += bytes;
    }
    auto t = torch::empty({static_cast<int64_t>(states.size())}, torch::kUInt8);
    if (!states.empty()) std::memcpy(t.data_ptr(), states.data(), states.size());
    archive.write("env_states", t);
    archive.write("env_state_sizes", torch::tensor(sizes, torch::kInt64));
}

namespace {

// Env i's state bytes: from the packed records, or from "env<i>" as checkpoints before the packed
// layout stored them.
class EnvStates {
  public:
    EnvStates(const TensorArchive& archive, int num_envs) : archive_(archive) {
        packed_ = archive.try_read("env_state_sizes", sizes_);
        if (!packed_) return;
        archive.read("env_states", states_);
        if (sizes_.scalar_type() != torch::kInt64 || sizes_.dim() != 1 ||
            sizes_.size(0) != num_envs || states_.scalar_type() != torch::kUInt8 ||
            states_.dim() != 1) {
            throw std::runtime_error("checkpoint: env_states/env_state_sizes are not " +
                                     std::to_string(num_envs) + " byte strings");
        }
        sizes_ = sizes_.contiguous();
        states_ = states_.contiguous();
        int64_t total = 0;
        for (int64_t i = 0; i < num_envs; ++i) {
            const int64_t size = sizes_.data_ptr<int64_t>()[i];
            if (size < 0 || size > states_.numel() - total) {
                throw std::runtime_error("checkpoint: env_state_sizes do not tile env_states");
            }
            total += size;
        }
        if (total != states_.numel())
            throw std::runtime_error("checkpoint: env_state_sizes do not tile env_states");
    }

    std::string next(int i) {
        if (packed_) {
            const int64_t size = sizes_.data_ptr<int64_t>()[i];
            std::string bytes(static_cast<const char*>(states_.data_ptr()) + offset_,
                              static_cast<size_t>(size));
            offset_ += size;
            return bytes;
        }
        torch::Tensor t;
        archive_.read("env" + std::to_string(i), t);
        if (t.scalar_type() != torch::kUInt8 || t.dim() != 1) {
            throw std::runtime_error("checkpoint: env" + std::to_string(i) +
                                     " is not a byte array");
        }
        t = t.contiguous();
        return std::string(static_cast<const char*>(t.data_ptr()), t.numel());
    }

  private:
    const TensorArchive& archive_;
    bool packed_ = false;
    torch::Tensor sizes_, states_;
    int64_t offset_ = 0;
};

}  // namespace

void VecEnv::load(const TensorArchive& archive) {
    torch::Tensor n, ret, len;
    archive.read("num_envs", n);
    if (n.item<int64_t>() != num_envs()) {
        throw std::runtime_error("checkpoint has " + std::to_string(n.item<int64_t>()) +
                                 " envs, this run " + std::to_string(num_envs()));
    }
    torch::Tensor obs, start;
    archive.read("obs", obs);
    archive.read("episode_start", start);
    if (obs.sizes() != obs_.sizes() || start.sizes() != episode_start_.sizes()) {
        throw std::runtime_error("checkpoint: env observations of shape " + c10::str(obs.sizes()) +
                                 ", this run " + c10::str(obs_.sizes()));
    }
    obs_.copy_(obs);
    episode_start_.copy_(start);
    archive.read("running_return", ret);
    archive.read("running_length", len);
    if (ret.scalar_type() != torch::kFloat64 || len.scalar_type() != torch::kInt64 ||
        ret.numel() != num_envs() || len.numel() != num_envs()) {
        throw std::runtime_error("checkpoint: running_return/running_length are not " +
                                 std::to_string(num_envs()) + " float64/int64 values");
    }
    ret = ret.contiguous();
    len = len.contiguous();
    EnvStates states(archive, num_envs());
    for (int i = 0; i < num_envs(); ++i) {
        running_return_[i] = ret.data_ptr<double>()[i];
        running_length_[i] = len.data_ptr<int64_t>()[i];
        const std::string bytes = states.next(i);
        if (!envs_[i]->load_state(bytes)) {
            throw std::runtime_error("env " + spec().name + " cannot load its state");
        }
    }
}

std::unique_ptr<VecEnv> make_vec_env(const std::string& env_name, const EnvOptions& options,
                                     int num_envs, int num_threads) {
    if (num_envs < 1) throw std::invalid_argument("num_envs must be >= 1");
    std::vector<std::unique_ptr<Env>> envs;
    for (int i = 0; i < num_envs; ++i) envs.push_back(env_registry().make(env_name, options));
    return std::make_unique<VecEnv>(std::move(envs), num_threads);
}

}  // namespace acerac
