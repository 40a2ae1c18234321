// Critics of a state and an action, Q(s, a) = MLP([s, a]), and the twin critics with
// Polyak-averaged targets that SAC and TD3 learn (docs/baselines.md#twin-critics): two online
// critics regressed on one target built from the smaller of two target critics.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "acerac/core/agent/mlp.h"

namespace acerac {

class StateArchive;

// Q(s, a) from one MLP over concat(s, a), LibTorch's default initialisation; output [B].
class QNetworkImpl : public torch::nn::Module {
  public:
    QNetworkImpl(int64_t obs_dim, int64_t act_dim, const NetworkOptions& network);
    torch::Tensor forward(const torch::Tensor& obs, const torch::Tensor& action);
    Mlp& mlp() { return mlp_; }

  private:
    Mlp mlp_{nullptr};
};
TORCH_MODULE(QNetwork);

struct TwinValues {
    torch::Tensor q1, q2;  // [B] each
    torch::Tensor min() const { return torch::min(q1, q2); }
};

class TwinQ {
  public:
    // Built in the order q1, q2, q1_target, q2_target from the global generator; the targets then
    // start as copies of the online critics and learn only by soft_update (no gradients).
    TwinQ(int64_t obs_dim, int64_t act_dim, const NetworkOptions& network);

    TwinValues online(const torch::Tensor& obs, const torch::Tensor& action);
    // The target critics' values, without gradients.
    TwinValues target(const torch::Tensor& obs, const torch::Tensor& action);
    torch::Tensor q1(const torch::Tensor& obs, const torch::Tensor& action);

    // The online critics' parameters (q1's, then q2's): what the critics' optimiser steps.
    std::vector<torch::Tensor> parameters() const;
    // Only q1 takes gradients while false: a deterministic actor's loss through Q1 alone (TD3).
    void set_q1_requires_grad(bool requires_grad);
    // Targets <- tau * online + (1 - tau) * targets.
    void soft_update(double tau);

    // Checkpoint records q1/, q2/, q1_target/, q2_target/ (each critic's MLP under mlp.). With
    // read_bare_mlp_keys a load also takes records without the mlp. level (TD3 before 0.3
    // kept bare MLPs as critics).
    void state(StateArchive& state, bool read_bare_mlp_keys = false);

    QNetwork& q1_network() { return q1_; }
    QNetwork& q2_network() { return q2_; }
    QNetwork& q1_target_network() { return q1_target_; }
    QNetwork& q2_target_network() { return q2_target_; }

  private:
    QNetwork q1_{nullptr}, q2_{nullptr}, q1_target_{nullptr}, q2_target_{nullptr};
};

}  // namespace acerac
