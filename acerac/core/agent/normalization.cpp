#include "acerac/core/agent/normalization.h"

#include <torch/torch.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace acerac {

namespace {

constexpr double kEpsilon = 1e-8;  // inside the square root, as SB3

}  // namespace

RunningMoments::RunningMoments(int64_t dim)
    : mean_(torch::zeros({dim}, torch::kFloat64)), m2_(torch::zeros({dim}, torch::kFloat64)) {}

void RunningMoments::update(const torch::Tensor& batch) {
    const torch::Tensor x = batch.to(torch::kFloat64).reshape({-1, mean_.size(0)});
    const int64_t n = x.size(0);
    if (n == 0) return;
    const torch::Tensor batch_mean = x.mean(0);
    const torch::Tensor batch_m2 = (x - batch_mean).pow(2).sum(0);
    // Chan et al.: the merged M2 adds the spread between the two means.
    const double total = static_cast<double>(count_ + n);
    const torch::Tensor delta = batch_mean - mean_;
    mean_ = mean_ + delta * (static_cast<double>(n) / total);
    m2_ = m2_ + batch_m2 + delta.pow(2) * (static_cast<double>(count_) * n / total);
    count_ += n;
}

torch::Tensor RunningMoments::variance() const {
    if (count_ == 0) return torch::ones_like(m2_);
    return m2_ / static_cast<double>(count_);
}

void RunningMoments::state(StateArchive& state, const std::string& prefix) {
    state.counter(prefix + "count", count_);
    state.tensor(prefix + "mean", mean_);
    state.tensor(prefix + "m2", m2_);
    if (!state.saving() && !state.collecting() && count_ < 0) {
        throw DamagedValue(prefix + "count is negative");
    }
}

Normalizer::Normalizer(const NormalizationOptions& options, int obs_dim, int num_envs,
                       double discount)
    : options_(options),
      discount_(discount),
      obs_moments_(obs_dim),
      return_moments_(1),
      running_return_(torch::zeros({num_envs}, torch::kFloat64)) {
    options_.validate();
    if (!(discount >= 0.0 && discount <= 1.0)) {
        throw std::invalid_argument("reward normalisation: the discount must be in [0, 1] (got " +
                                    std::to_string(discount) + ")");
    }
}

void Normalizer::observe_obs(const torch::Tensor& obs) {
    if (normalizes_obs()) obs_moments_.update(obs);
}

void Normalizer::observe_rewards(const torch::Tensor& reward, const torch::Tensor& episode_ended) {
    if (!normalizes_reward()) return;
    running_return_ = running_return_ * discount_ + reward.to(torch::kFloat64);
    return_moments_.update(running_return_);
    running_return_.masked_fill_(episode_ended.to(torch::kBool), 0.0);
}

torch::Tensor Normalizer::obs(const torch::Tensor& obs) const {
    if (!normalizes_obs()) return obs;
    const double clip = options_.normalize_clip();
    const torch::Tensor scale = (obs_moments_.variance() + kEpsilon).sqrt();
    return ((obs.to(torch::kFloat64) - obs_moments_.mean()) / scale)
        .clamp(-clip, clip)
        .to(torch::kFloat32);
}

torch::Tensor Normalizer::reward(const torch::Tensor& reward) const {
    if (!normalizes_reward()) return reward;
    const double clip = options_.normalize_clip();
    const double scale = std::sqrt(return_moments_.variance().item<double>() + kEpsilon);
    return (reward.to(torch::kFloat64) / scale).clamp(-clip, clip).to(torch::kFloat32);
}

void Normalizer::state(StateArchive& state) {
    if (normalizes_obs()) obs_moments_.state(state, "normalization/obs/");
    if (normalizes_reward()) {
        return_moments_.state(state, "normalization/return/");
        state.tensor("normalization/running_return", running_return_);
    }
}

}  // namespace acerac
