// The Gaussian AR(1) exploration noise (ACERAC's eq. (4), docs/acerac.md#policy-and-noise), which
// is also white noise (α = 0) and Ornstein–Uhlenbeck noise (α = exp(−θ·dt)), and the matrices of
// its window distributions: Λ0, Λ1, B and the closed-form precisions used by ACERAC's density
// ratios (docs/noise.md#markov-processes).
//
// Notation (docs/acerac.md#window-matrices). For a window of n steps, k, l = 0..n-1:
//   Λ0ⁿ[k,l] = α^|k-l|                 Ω0ⁿ = Λ0ⁿ ⊗ C   joint covariance of n stationary noises
//   bⁿ      = (α, α², …, αⁿ)ᵀ          Bⁿ  = bⁿ ⊗ I_d  E[ξ_{t..t+n-1} | ξ_{t-1}] = Bⁿ ξ_{t-1}
//   Λ1ⁿ     = Λ0ⁿ − bⁿ bⁿᵀ              Ω1ⁿ = Λ1ⁿ ⊗ C   covariance given ξ_{t-1}
// Vectors are time-major: block k holds the d action dimensions of step t+k. C = σ² I here (the
// paper's C = diag(σ²) with one σ for every dimension), so Ω⁻¹ = Λ⁻¹ ⊗ I / σ².
#pragma once

#include <torch/types.h>

#include <cstdint>
#include <string>

#include "acerac/core/noise/noise.h"

namespace acerac {

// ---- Window matrices (float64, [n, n] unless said otherwise) ----

torch::Tensor ar1_lambda0(int64_t n, double alpha);  // Λ0ⁿ
torch::Tensor ar1_lambda1(int64_t n, double alpha);  // Λ1ⁿ
torch::Tensor ar1_b(int64_t n, double alpha);        // bⁿ, [n]

// Closed-form inverses (block-tridiagonal precisions, docs/acerac.md#closed-form-precisions): no
// matrix inversion.
//   (Λ1ⁿ)⁻¹ = tridiag(−α; 1+α², …, 1+α², 1) / (1−α²)
//   (Λ0ⁿ)⁻¹ = tridiag(−α; 1, 1+α², …, 1+α², 1) / (1−α²)      (= [1] for n = 1)
torch::Tensor ar1_lambda0_inverse(int64_t n, double alpha);
torch::Tensor ar1_lambda1_inverse(int64_t n, double alpha);

// Full Kronecker forms for d action dimensions with C = σ² I: [n·d, n·d] (and [n·d, d] for B).
// Used by tests and documentation; the update never builds them.
torch::Tensor ar1_omega0(int64_t n, double alpha, double sigma, int64_t d);
torch::Tensor ar1_omega1(int64_t n, double alpha, double sigma, int64_t d);
torch::Tensor ar1_bmatrix(int64_t n, double alpha, int64_t d);

// (Λ0^m)⁻¹ and (Λ1^m)⁻¹ for every prefix m = 1..τ, each zero-padded to τ×τ: [τ, τ, τ] float64.
// Row m-1 is the time-only precision of the prefix of m steps
// (docs/acerac.md#all-prefixes-at-once).
struct Ar1Precisions {
    torch::Tensor p0;  // no predecessor: the window starts its episode (Ω0)
    torch::Tensor p1;  // predecessor known: conditional on ξ_{t-1} (Ω1)
};
Ar1Precisions ar1_prefix_precisions(int64_t window_length, double alpha);

// Quadratic forms xᵀ (Ω^m)⁻¹ x for all prefixes m = 1..τ at once.
//   x: [B, τ, d] centred noise estimates (positions past the window's end must be zero or unused).
//   has_prev: [B] bool or float, selects Ω1 (true) or Ω0 (false) per row.
// Returns [B, τ]: column m-1 is the form over the first m steps. Differentiable in x. Cost: a
// [B, τ, τ] Gram matrix and one small matmul, because Ω⁻¹ = Λ⁻¹ ⊗ I/σ² turns the form into
// Σ_kl Λ⁻¹[k,l] ⟨x_k, x_l⟩ / σ² (docs/acerac.md#all-prefixes-at-once).
torch::Tensor ar1_prefix_quadratic_forms(const torch::Tensor& x, const torch::Tensor& has_prev,
                                         const Ar1Precisions& precisions, double sigma);

// ---- The noise process itself ----

// Per-env AR(1) noise, eq. (4): ξ ~ N(0, C) when an env restarts (NoiseProcess::reset), otherwise
// ξ_t = α ξ_{t-1} + √(1−α²) ε_t, ε_t ~ N(0, C). Marginally N(0, C) at every step, correlation α^k
// at lag k. One ε per env and dimension per step, restarting or not, so the draws of one env do
// not depend on the others' episode boundaries.
class Ar1Noise : public NoiseProcess {
  public:
    // name: "ar1", or "white" (α = 0) or "ou" (α = exp(−θ·dt)) built by make_noise.
    Ar1Noise(int num_envs, int64_t dim, double alpha, double sigma, torch::Generator generator,
             NoiseReset reset = NoiseReset::kAtEpisodeStart, std::string name = "ar1");

    double alpha() const { return alpha_; }
    const torch::Tensor& state() const { return last(); }  // the last ξ, [N, dim]

    // Window likelihoods, one action dimension, float64 (σ² included; ⊗ I_d for d dimensions):
    torch::Tensor window_covariance(int64_t n) const override;  // σ² Λ0ⁿ
    torch::Tensor window_precision(int64_t n) const;            // (σ² Λ0ⁿ)⁻¹, closed form
    // Given the previous sample: E[ξ_{t..t+n-1} | ξ_{t-1}] = bⁿ ξ_{t-1}, covariance σ² Λ1ⁿ.
    torch::Tensor conditional_mean(int64_t n) const;  // bⁿ, [n]
    torch::Tensor conditional_covariance(int64_t n) const;
    torch::Tensor conditional_precision(int64_t n) const;  // (σ² Λ1ⁿ)⁻¹, closed form
    const Ar1Noise* markov() const override { return this; }

  private:
    torch::Tensor advance(const torch::Tensor& fresh) override;

    double alpha_;
};

}  // namespace acerac
