// Helpers of the ACERAC tests (both critics): full-covariance window densities written from their
// definition, finite differences, small float64 networks and a hand-made minibatch.
#pragma once

#include <torch/torch.h>

#include <cmath>
#include <functional>
#include <vector>

#include "acerac/algorithm/acerac_agent.h"
#include "acerac/algorithm/window_sampler.h"
#include "acerac/core/agent/mlp.h"
#include "tests/support/agent_harness.h"

namespace acerac::algorithm::testing {

inline torch::TensorOptions f64() { return torch::TensorOptions().dtype(torch::kFloat64); }

// Time covariance of an AR(1) window from its linear-map form (see test_ar1_noise.cpp).
inline torch::Tensor window_covariance(int64_t n, double a, bool conditional, double sigma,
                                       int64_t d) {
    auto g = torch::zeros({n, n}, f64());
    for (int64_t k = 0; k < n; ++k) {
        if (!conditional) g[k][0] = std::pow(a, k);
        for (int64_t j = conditional ? 0 : 1; j <= k; ++j)
            g[k][j] = std::sqrt(1 - a * a) * std::pow(a, k - j);
    }
    return torch::kron(g.mm(g.t()), torch::eye(d, f64()) * (sigma * sigma));
}

inline torch::Tensor mvn_log_density(const torch::Tensor& x, const torch::Tensor& mu,
                                     const torch::Tensor& cov) {
    auto l = torch::linalg::cholesky(cov);
    auto z = torch::linalg::solve_triangular(l, (x - mu).unsqueeze(1), false, true, false);
    return -0.5 * z.square().sum() - l.diagonal().log().sum() -
           0.5 * static_cast<double>(x.size(0)) * std::log(2 * M_PI);
}

// Central finite differences of f over every parameter element.
inline std::vector<torch::Tensor> finite_differences(acerac::Mlp& net,
                                                     const std::function<double()>& f) {
    std::vector<torch::Tensor> grads;
    const double h = 1e-6;
    torch::NoGradGuard no_grad;
    for (auto& p : net->parameters()) {
        auto g = torch::zeros_like(p);
        auto flat = p.view({-1});
        auto gflat = g.view({-1});
        for (int64_t i = 0; i < flat.numel(); ++i) {
            const double x = flat[i].item<double>();
            flat[i] = x + h;
            const double up = f();
            flat[i] = x - h;
            const double down = f();
            flat[i] = x;
            gflat[i] = (up - down) / (2 * h);
        }
        grads.push_back(g);
    }
    return grads;
}

inline acerac::Mlp small_net(int64_t in, int64_t out) {
    acerac::MlpOptions o;
    o.in = in;
    o.out = out;
    o.hidden = {5, 4};
    acerac::Mlp net(o);
    net->to(torch::kFloat64);
    return net;
}

// A hand-made minibatch: mixed lengths, predecessors, a termination, means slightly off the
// current policy (so ratios ≠ 1) and inputs large enough for the bound penalty to act.
inline WindowBatch random_batch(acerac::Mlp& actor, int64_t batch, int64_t window_length,
                                int64_t obs_dim, int64_t d, double sigma) {
    torch::NoGradGuard no_grad;
    WindowBatch w;
    w.obs = torch::randn({batch, window_length, obs_dim}, f64()) * 2.0;
    w.next_obs = torch::randn({batch, window_length, obs_dim}, f64()) * 2.0;
    w.mean = actor->forward(w.obs.reshape({-1, obs_dim})).reshape({batch, window_length, d}) +
             0.1 * torch::randn({batch, window_length, d}, f64());
    w.action = w.mean + sigma * torch::randn({batch, window_length, d}, f64());
    w.reward = torch::randn({batch, window_length}, f64());
    const std::vector<int64_t> lengths = {3, 1, 2, 3, 2, 3, 1};
    const std::vector<double> prev = {1, 0, 1, 1, 0, 0, 1};
    w.valid = torch::zeros({batch, window_length}, f64());
    w.terminated = torch::zeros({batch, window_length}, f64());
    for (int64_t r = 0; r < batch; ++r) w.valid[r].narrow(0, 0, lengths[r]).fill_(1.0);
    w.terminated[2][1] = 1.0;  // row 2 ends in a terminal state after its 2nd step
    w.terminated[6][0] = 1.0;
    w.has_prev = torch::tensor(prev, f64());
    w.prev_obs = torch::randn({batch, obs_dim}, f64()) * 2.0;
    w.prev_mean = actor->forward(w.prev_obs) + 0.1 * torch::randn({batch, d}, f64());
    w.prev_action = w.prev_mean + sigma * torch::randn({batch, d}, f64());
    // Padding is garbage on purpose: it must not matter.
    w.reward.masked_fill_(w.valid == 0, 1e30);
    return w;
}

// The replay both critics' episode-flag tests use: episode A in rows 0-1, terminated at row 1;
// episode B in rows 2-4, truncated at row 4 (obs dim 3). Returns the length-4 windows that start
// at rows 0 and 3.
inline Windows terminated_then_truncated(AceracAgent& agent) {
    acerac::testing::feed(agent,
                          {{1.f, false, false, true},
                           {2.f, true, false, false},
                           {3.f, false, false, true},
                           {4.f, false, false, false},
                           {5.f, false, true, false}},
                          3);
    return WindowSampler::windows_at(agent.replay(), torch::tensor({0, 3}),
                                     torch::zeros({2}, torch::kInt64), 4);
}

}  // namespace acerac::algorithm::testing
