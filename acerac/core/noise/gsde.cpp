#include "acerac/core/noise/gsde.h"

#include <torch/torch.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace acerac {

StateDependentNoise::StateDependentNoise(int64_t feature_dim, int64_t act_dim,
                                         const GsdeSettings& settings)
    : settings_(settings),
      log_std_(torch::full({feature_dim, act_dim}, settings.log_std_init, torch::kFloat32)
                   .requires_grad_()) {
    if (feature_dim < 1 || act_dim < 1) {
        throw std::invalid_argument("gSDE needs features and actions (got " +
                                    std::to_string(feature_dim) + " x " + std::to_string(act_dim) +
                                    ")");
    }
    if (!std::isfinite(settings.log_std_init)) {
        throw std::invalid_argument("--sde-log-std-init must be finite (got " +
                                    std::to_string(settings.log_std_init) + ")");
    }
}

torch::Tensor StateDependentNoise::std() const {
    if (!settings_.expln) return log_std_.exp();
    // Both branches are evaluated: clamp each to its own side so neither makes inf or NaN.
    const torch::Tensor below = log_std_.clamp_max(0.0).exp();
    const torch::Tensor above = torch::log1p(log_std_.clamp_min(0.0)) + 1.0;
    return torch::where(log_std_ <= 0.0, below, above);
}

torch::Tensor StateDependentNoise::draw(int64_t n, torch::Generator& generator) const {
    if (n < 1) throw std::invalid_argument("gSDE: a draw needs n >= 1 matrices");
    const torch::Tensor xi =
        torch::randn({n, feature_dim(), act_dim()}, generator, torch::kFloat32);
    return std().unsqueeze(0) * xi;
}

torch::Tensor StateDependentNoise::features(const torch::Tensor& latent) const {
    return settings_.learn_features ? latent : latent.detach();
}

torch::Tensor StateDependentNoise::noise(const torch::Tensor& z, const torch::Tensor& matrices) {
    const int64_t n = matrices.size(0);
    if (n == 1) return torch::matmul(z, matrices[0]);
    if (n != z.size(0)) {
        throw std::logic_error("gSDE: " + std::to_string(z.size(0)) + " states for " +
                               std::to_string(n) + " exploration matrices");
    }
    return torch::bmm(z.unsqueeze(1), matrices).squeeze(1);  // [B,1,F] x [B,F,A]
}

torch::Tensor StateDependentNoise::variance(const torch::Tensor& z) const {
    return torch::matmul(z.pow(2), std().pow(2)) + settings_.epsilon;
}

torch::Tensor StateDependentNoise::state_log_std(const torch::Tensor& z) const {
    return 0.5 * variance(z).log();
}

torch::Tensor StateDependentNoise::log_prob(const torch::Tensor& u, const torch::Tensor& mean,
                                            const torch::Tensor& z) const {
    const torch::Tensor var = variance(z);
    const double log_2pi = std::log(2.0 * M_PI);
    return (-0.5 * ((u - mean).pow(2) / var + var.log() + log_2pi)).sum(-1);
}

torch::Tensor StateDependentNoise::entropy(const torch::Tensor& z) const {
    return (0.5 * (variance(z).log() + std::log(2.0 * M_PI) + 1.0)).sum(-1);
}

void GsdeActing::before_step(const StateDependentNoise& sde, int64_t step, bool period_start,
                             torch::Generator& generator) {
    if (!matrices_.defined() || period_start || (freq_ > 0 && step % freq_ == 0)) {
        torch::NoGradGuard no_grad;
        matrices_ = sde.draw(num_envs_, generator).detach();
    }
}

torch::Tensor GsdeActing::noise(const torch::Tensor& z) const {
    if (!matrices_.defined()) throw std::logic_error("gSDE: acting before the first draw");
    return StateDependentNoise::noise(z, matrices_);
}

void GsdeActing::state(StateArchive& state, const std::string& prefix,
                       const StateDependentNoise& sde) {
    torch::Tensor stored = matrices_;
    state.optional_tensor(prefix + "matrices", stored);
    if (state.saving() || state.collecting()) return;
    const std::vector<int64_t> want{num_envs_, sde.feature_dim(), sde.act_dim()};
    if (stored.defined() && stored.sizes() != c10::IntArrayRef(want)) {
        throw std::runtime_error("checkpoint: " + prefix + "matrices has shape " +
                                 c10::str(stored.sizes()) + ", want " +
                                 c10::str(c10::IntArrayRef(want)));
    }
    matrices_ = stored;
}

}  // namespace acerac
