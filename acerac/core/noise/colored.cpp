#include "acerac/core/noise/colored.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "acerac/core/base/memory_budget.h"

namespace acerac {

namespace {

torch::TensorOptions f64() { return torch::TensorOptions().dtype(torch::kFloat64); }

void check_chunk(int64_t n, double beta) {
    if (n < 1) {
        throw std::invalid_argument("colored noise: chunk length must be >= 1 (got " +
                                    std::to_string(n) + ")");
    }
    if (!(beta >= 0 && std::isfinite(beta))) {
        throw std::invalid_argument("colored noise: beta must be >= 0 and finite (got " +
                                    std::to_string(beta) + ")");
    }
}

}  // namespace

torch::Tensor colored_spectrum(int64_t n, double beta) {
    check_chunk(n, beta);
    auto w2 = torch::ones({n}, f64());
    auto a = w2.accessor<double, 1>();
    // Frequency k/n for k <= n/2, mirrored above (a real signal's spectrum is symmetric); the DC
    // bin takes the lowest frequency's weight 1/n instead of 1/0.
    for (int64_t k = 0; k < n; ++k) {
        const int64_t folded = std::max<int64_t>(std::min(k, n - k), 1);
        a[k] = n == 1 ? 1.0 : std::pow(static_cast<double>(folded) / n, -beta);
    }
    return w2;
}

// x_t = (1/n) Σ_k X_k e^{2πikt/n} with X_{n−k} = conj(X_k), X_k = A_k (a_k + i b_k) for
// 0 < k < n/2 and real X_k = √2 A_k a_k at k = 0 (and n/2), all a, b ~ N(0, 1) independent, gives
// Cov(x_s, x_t) = (2/n²) Σ_{k<n} A_k² cos(2πk(s−t)/n) (docs/noise.md#colored-noise).
torch::Tensor colored_autocovariance(int64_t n, double beta, double sigma) {
    const auto w2 = colored_spectrum(n, beta);
    const auto k = torch::arange(n, f64());
    const auto h = torch::arange(n, f64());
    const auto cosines = torch::cos(2.0 * M_PI * torch::outer(h, k) / static_cast<double>(n));
    return cosines.mv(w2) * (sigma * sigma / w2.sum().item<double>());
}

torch::Tensor colored_window_covariance(int64_t m, int64_t offset, int64_t n, double beta,
                                        double sigma) {
    if (m < 1 || offset < 0 || offset >= n) {
        throw std::invalid_argument("colored window: need m >= 1 and 0 <= offset < chunk (got m " +
                                    std::to_string(m) + ", offset " + std::to_string(offset) +
                                    ", chunk " + std::to_string(n) + ")");
    }
    const auto r = colored_autocovariance(n, beta, sigma);
    const auto ra = r.accessor<double, 1>();
    auto c = torch::zeros({m, m}, f64());
    auto a = c.accessor<double, 2>();
    for (int64_t i = 0; i < m; ++i)
        for (int64_t j = 0; j < m; ++j)
            if ((offset + i) / n == (offset + j) / n) a[i][j] = ra[std::abs(i - j)];
    return c;
}

ColoredNoise::ColoredNoise(int num_envs, int64_t dim, double beta, int64_t chunk, double sigma,
                           torch::Generator generator, NoiseReset reset, std::string name)
    : NoiseProcess(std::move(name), num_envs, dim, sigma, reset, std::move(generator)),
      beta_(beta),
      chunk_(chunk) {
    check_chunk(chunk, beta);
    // The spectrum, each env's chunk (float32) and a redraw's FFT intermediates (~32 B a value).
    const double values = static_cast<double>(chunk) * num_envs * static_cast<double>(dim);
    require_memory(8.0 * static_cast<double>(chunk) + 36.0 * values,
                   "--noise-chunk " + std::to_string(chunk) + ": the colored noise's chunks",
                   std::to_string(chunk) + " steps x " + std::to_string(num_envs) + " envs x " +
                       std::to_string(dim) + " dims x 36 B");
    // A_k = c·w_k with c chosen so that Var(x_t) = (2c²/n²) Σ_k w_k² = σ².
    const auto w2 = colored_spectrum(chunk, beta);
    const double c = sigma * static_cast<double>(chunk) / std::sqrt(2.0 * w2.sum().item<double>());
    amplitude_ = w2.narrow(0, 0, chunk / 2 + 1).sqrt() * c;
    buffer_ = torch::zeros({num_envs, chunk, dim});
    position_ = torch::zeros({num_envs}, torch::kInt64);
}

torch::Tensor ColoredNoise::draw_chunks(int64_t count) {
    const int64_t bins = chunk_ / 2 + 1;
    auto re = torch::randn({count, dim(), bins}, generator(), torch::kFloat64);
    auto im = torch::randn({count, dim(), bins}, generator(), torch::kFloat64);
    // The DC coefficient (and the Nyquist one for even n) is real: its whole variance, 2A², goes
    // to the real part.
    std::vector<int64_t> real_bins = {0};
    if (chunk_ % 2 == 0 && bins > 1) real_bins.push_back(bins - 1);
    for (int64_t k : real_bins) {
        im.select(2, k).zero_();
        re.select(2, k).mul_(std::sqrt(2.0));
    }
    const auto coefficients = torch::complex(re * amplitude_, im * amplitude_);
    // irfft's default ("backward") normalisation is the 1/n of the inverse DFT.
    const auto x = torch::fft::irfft(coefficients, chunk_, /*dim=*/2);  // [count, dim, chunk]
    return x.transpose(1, 2).to(torch::kFloat32).contiguous();
}

torch::Tensor ColoredNoise::advance(const torch::Tensor& fresh) {
    const auto need = torch::logical_or(fresh, position_ >= chunk_);
    const auto envs = need.nonzero().squeeze(1);
    if (envs.numel() > 0) {
        buffer_.index_put_({envs}, draw_chunks(envs.numel()));
        position_.index_put_({envs}, 0);
    }
    const auto rows = torch::arange(num_envs(), torch::kInt64);
    auto out = buffer_.index({rows, position_});  // [N, dim]
    position_ = position_ + 1;
    return out;
}

torch::Tensor ColoredNoise::window_covariance(int64_t m) const {
    if (m > chunk_) {
        throw std::invalid_argument("colored window of " + std::to_string(m) +
                                    " samples does not fit a chunk of " + std::to_string(chunk_));
    }
    return colored_window_covariance(m, 0, chunk_, beta_, sigma());
}

torch::Tensor ColoredNoise::window_covariance(int64_t m, int64_t offset) const {
    return colored_window_covariance(m, offset, chunk_, beta_, sigma());
}

void ColoredNoise::extra_state(StateArchive& state, const std::string& prefix) {
    checked_tensor(state, prefix + "chunk", buffer_);
    checked_tensor(state, prefix + "position", position_);
}

}  // namespace acerac
