#include "acerac/core/noise/ar1.h"

#include <torch/torch.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace acerac {

namespace {

torch::TensorOptions f64() { return torch::TensorOptions().dtype(torch::kFloat64); }

void check_window(int64_t n, double alpha) {
    if (n < 1)
        throw std::invalid_argument("AR(1) window length must be >= 1 (got " + std::to_string(n) +
                                    ")");
    if (!(alpha >= 0.0 && alpha < 1.0)) {
        throw std::invalid_argument("AR(1) alpha must be in [0, 1) (got " + std::to_string(alpha) +
                                    ")");
    }
}

}  // namespace

// E ξ_{t+k} ξ_{t+l}ᵀ = α^|k-l| C (docs/acerac.md#window-matrices).
torch::Tensor ar1_lambda0(int64_t n, double alpha) {
    check_window(n, alpha);
    auto m = torch::empty({n, n}, f64());
    auto a = m.accessor<double, 2>();
    for (int64_t k = 0; k < n; ++k)
        for (int64_t l = 0; l < n; ++l) a[k][l] = std::pow(alpha, std::abs(k - l));
    return m;
}

// E[ξ_{t+k} | ξ_{t-1}] = α^{k+1} ξ_{t-1} (docs/acerac.md#window-matrices).
torch::Tensor ar1_b(int64_t n, double alpha) {
    check_window(n, alpha);
    auto v = torch::empty({n}, f64());
    auto a = v.accessor<double, 1>();
    for (int64_t k = 0; k < n; ++k) a[k] = std::pow(alpha, k + 1);
    return v;
}

// Λ1ⁿ[k,l] = α^|k-l| − α^{k+l+2}, i.e. Λ0ⁿ − bⁿ bⁿᵀ (docs/acerac.md#window-matrices).
torch::Tensor ar1_lambda1(int64_t n, double alpha) {
    check_window(n, alpha);
    auto m = torch::empty({n, n}, f64());
    auto a = m.accessor<double, 2>();
    for (int64_t k = 0; k < n; ++k)
        for (int64_t l = 0; l < n; ++l)
            a[k][l] = std::pow(alpha, std::abs(k - l)) - std::pow(alpha, k + l + 2);
    return m;
}

namespace {

// tridiag(−α; first, 1+α², …, 1+α², 1) / (1−α²): the precision of an AR(1) window. The last
// diagonal entry is 1 because nothing after the window constrains its last step; the first is
// 1 (stationary start, Λ0) or 1+α² (start conditioned on ξ_{t-1}, Λ1).
torch::Tensor tridiagonal_precision(int64_t n, double alpha, double first) {
    auto m = torch::zeros({n, n}, f64());
    auto a = m.accessor<double, 2>();
    const double inner = 1.0 + alpha * alpha;
    for (int64_t k = 0; k < n; ++k) {
        a[k][k] = k == n - 1 ? 1.0 : inner;
        if (k + 1 < n) a[k][k + 1] = a[k + 1][k] = -alpha;
    }
    if (n > 1) a[0][0] = first;
    return m / (1.0 - alpha * alpha);
}

}  // namespace

torch::Tensor ar1_lambda0_inverse(int64_t n, double alpha) {
    check_window(n, alpha);
    // One stationary step has variance 1: its precision is 1, not the tridiagonal's 1/(1−α²).
    if (n == 1) return torch::ones({1, 1}, f64());
    return tridiagonal_precision(n, alpha, 1.0);
}

torch::Tensor ar1_lambda1_inverse(int64_t n, double alpha) {
    check_window(n, alpha);
    return tridiagonal_precision(n, alpha, 1.0 + alpha * alpha);
}

// Eqs. (6), (7) with C = σ² I: Ω = Λ ⊗ C, B = b ⊗ I_d.
torch::Tensor ar1_omega0(int64_t n, double alpha, double sigma, int64_t d) {
    return torch::kron(ar1_lambda0(n, alpha), torch::eye(d, f64()) * (sigma * sigma));
}

torch::Tensor ar1_omega1(int64_t n, double alpha, double sigma, int64_t d) {
    return torch::kron(ar1_lambda1(n, alpha), torch::eye(d, f64()) * (sigma * sigma));
}

torch::Tensor ar1_bmatrix(int64_t n, double alpha, int64_t d) {
    return torch::kron(ar1_b(n, alpha).unsqueeze(1), torch::eye(d, f64()));
}

Ar1Precisions ar1_prefix_precisions(int64_t window_length, double alpha) {
    check_window(window_length, alpha);
    Ar1Precisions p{torch::zeros({window_length, window_length, window_length}, f64()),
                    torch::zeros({window_length, window_length, window_length}, f64())};
    for (int64_t m = 1; m <= window_length; ++m) {
        p.p0[m - 1].narrow(0, 0, m).narrow(1, 0, m).copy_(ar1_lambda0_inverse(m, alpha));
        p.p1[m - 1].narrow(0, 0, m).narrow(1, 0, m).copy_(ar1_lambda1_inverse(m, alpha));
    }
    return p;
}

torch::Tensor ar1_prefix_quadratic_forms(const torch::Tensor& x, const torch::Tensor& has_prev,
                                         const Ar1Precisions& precisions, double sigma) {
    const int64_t batch = x.size(0), window_length = x.size(1);
    if (precisions.p0.size(0) != window_length) {
        throw std::invalid_argument(
            "quadratic forms: window length " + std::to_string(window_length) +
            " but precisions for window length " + std::to_string(precisions.p0.size(0)));
    }
    // Δ[b,k,l] = ⟨x_k, x_l⟩, then q[b,m] = Σ_kl P_m[k,l] Δ[b,k,l]
    // (docs/acerac.md#all-prefixes-at-once).
    auto gram = torch::bmm(x, x.transpose(1, 2)).reshape({batch, window_length * window_length});
    auto p0 =
        precisions.p0.to(x.scalar_type()).reshape({window_length, window_length * window_length});
    auto p1 =
        precisions.p1.to(x.scalar_type()).reshape({window_length, window_length * window_length});
    auto q0 = torch::mm(gram, p0.t());
    auto q1 = torch::mm(gram, p1.t());
    auto prev = has_prev.to(torch::kBool).reshape({batch, 1});
    return torch::where(prev, q1, q0) / (sigma * sigma);
}

Ar1Noise::Ar1Noise(int num_envs, int64_t dim, double alpha, double sigma,
                   torch::Generator generator, NoiseReset reset, std::string name)
    : NoiseProcess(std::move(name), num_envs, dim, sigma, reset, std::move(generator)),
      alpha_(alpha) {
    check_window(1, alpha);
}

torch::Tensor Ar1Noise::advance(const torch::Tensor& fresh) {
    const auto& xi = last();
    // ε_t ~ N(0, C), one draw per env and dimension per step.
    auto eps = torch::randn(xi.sizes(), generator(), torch::kFloat32) * sigma();
    // White noise: every sample is its ε (the same numbers the recursion gives at α = 0).
    if (alpha_ == 0.0) return eps;
    // Eq. (4): ξ_1 = ε_1 at a restart, ξ_t = α ξ_{t-1} + √(1−α²) ε_t otherwise.
    return torch::where(fresh.reshape({-1, 1}), eps,
                        alpha_ * xi + std::sqrt(1.0 - alpha_ * alpha_) * eps);
}

torch::Tensor Ar1Noise::window_covariance(int64_t n) const {
    return ar1_lambda0(n, alpha_) * (sigma() * sigma());
}

torch::Tensor Ar1Noise::window_precision(int64_t n) const {
    return ar1_lambda0_inverse(n, alpha_) / (sigma() * sigma());
}

torch::Tensor Ar1Noise::conditional_mean(int64_t n) const { return ar1_b(n, alpha_); }

torch::Tensor Ar1Noise::conditional_covariance(int64_t n) const {
    return ar1_lambda1(n, alpha_) * (sigma() * sigma());
}

torch::Tensor Ar1Noise::conditional_precision(int64_t n) const {
    return ar1_lambda1_inverse(n, alpha_) / (sigma() * sigma());
}

}  // namespace acerac
