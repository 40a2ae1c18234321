// Generalised State-Dependent Exploration (gSDE; Raffin, Kober & Stulp, CoRL 2021), the maths as
// docs/noise.md#gsde writes it. The exploration of a policy with mean μ(s) is
//     ε(s) = θᵀ z(s),   θ_ij ~ N(0, σ_ij²),
// with z(s) the policy's last hidden features and θ an exploration matrix redrawn only now and
// then: between two draws the noise is a fixed linear function of the features, smooth along a
// trajectory however fine the control step. Per state the action is Gaussian,
//     u | s ~ N(μ(s), diag(Σ_i z_i(s)² σ_ij²)),
// which is what the losses' log-densities use; σ (log σ per feature × action) is learned.
#pragma once

#include <torch/types.h>

#include <cstdint>
#include <string>

#include "acerac/core/archive/state_archive.h"

namespace acerac {

struct GsdeSettings {
    double log_std_init = -2.0;   // every log σ_ij at the start
    bool expln = false;           // σ = expln(log σ) (SB3's use_expln) instead of exp(log σ)
    bool learn_features = false;  // let the losses through ε(s) train z(s) (else detached)
    double epsilon = 1e-6;        // added to each per-state variance, as SB3
};

// The distribution: log σ, exploration matrices, the noise they give and the per-state Gaussian.
class StateDependentNoise {
  public:
    StateDependentNoise(int64_t feature_dim, int64_t act_dim, const GsdeSettings& settings);

    int64_t feature_dim() const { return log_std_.size(0); }
    int64_t act_dim() const { return log_std_.size(1); }
    // log σ [F, A] (requires grad): the algorithm hands it to its optimiser and checkpoints it
    // with its parameters.
    torch::Tensor& log_std() { return log_std_; }
    // σ = exp(log σ), or with expln: exp(x) for x <= 0, 1 + log1p(x) above (grows slowly).
    torch::Tensor std() const;

    // n exploration matrices [n, F, A], θ = σ ⊙ ξ with ξ ~ N(0, 1) from `generator`
    // (reparameterised: a loss through them reaches log σ).
    torch::Tensor draw(int64_t n, torch::Generator& generator) const;

    // The features gSDE reads: z(s) itself, detached unless learn_features.
    torch::Tensor features(const torch::Tensor& latent) const;
    // ε(s) = θᵀ z [B, A] for features [B, F]: row b uses matrix b when there are B of them, the
    // one matrix when there is one.
    static torch::Tensor noise(const torch::Tensor& z, const torch::Tensor& matrices);
    // Σ_i z_i² σ_ij² + epsilon, [B, A].
    torch::Tensor variance(const torch::Tensor& z) const;
    // log of the per-state standard deviation, ½ log variance [B, A]: the Gaussian per state as
    // the (mean, log std) pair the algorithms' diagonal-Gaussian formulas take.
    torch::Tensor state_log_std(const torch::Tensor& z) const;
    // Σ_j log N(u_j; μ_j, variance_j), [B] (no tanh: a squashing caller adds its correction).
    torch::Tensor log_prob(const torch::Tensor& u, const torch::Tensor& mean,
                           const torch::Tensor& z) const;
    // Σ_j ½ log(2πe variance_j), [B].
    torch::Tensor entropy(const torch::Tensor& z) const;

  private:
    GsdeSettings settings_;
    torch::Tensor log_std_;  // [F, A]
};

// The exploration matrices an agent acts with: one per training env, kept between draws so that
// the noise is a fixed function of the state for `sample_freq` vector steps (<= 0: the agent
// says when, e.g. at each rollout start).
class GsdeActing {
  public:
    GsdeActing(int num_envs, int64_t sample_freq) : num_envs_(num_envs), freq_(sample_freq) {}

    // Before acting at vector step `step` of the period's clock: draws fresh matrices (detached)
    // when there are none, when `period_start` says so, or every sample_freq steps.
    void before_step(const StateDependentNoise& sde, int64_t step, bool period_start,
                     torch::Generator& generator);
    torch::Tensor noise(const torch::Tensor& z) const;  // [N, A] for the N envs' features
    const torch::Tensor& matrices() const { return matrices_; }

    void state(StateArchive& state, const std::string& prefix, const StateDependentNoise& sde);

  private:
    int num_envs_;
    int64_t freq_;
    torch::Tensor matrices_;  // [N, F, A]; undefined before the first draw
};

}  // namespace acerac
