#include "acerac/core/agent/twin_q.h"

#include "acerac/core/archive/state_archive.h"

namespace acerac {

QNetworkImpl::QNetworkImpl(int64_t obs_dim, int64_t act_dim, const NetworkOptions& network)
    : mlp_(register_module("mlp",
                           Mlp(mlp_options(obs_dim + act_dim, 1, network, /*normc_scale=*/0.0)))) {}

torch::Tensor QNetworkImpl::forward(const torch::Tensor& obs, const torch::Tensor& action) {
    return q_value(mlp_, obs, action);
}

TwinQ::TwinQ(int64_t obs_dim, int64_t act_dim, const NetworkOptions& network)
    : q1_(obs_dim, act_dim, network),
      q2_(obs_dim, act_dim, network),
      q1_target_(obs_dim, act_dim, network),
      q2_target_(obs_dim, act_dim, network) {
    init_target(*q1_target_, *q1_);
    init_target(*q2_target_, *q2_);
}

TwinValues TwinQ::online(const torch::Tensor& obs, const torch::Tensor& action) {
    return {q1_->forward(obs, action), q2_->forward(obs, action)};
}

TwinValues TwinQ::target(const torch::Tensor& obs, const torch::Tensor& action) {
    torch::NoGradGuard no_grad;
    return {q1_target_->forward(obs, action), q2_target_->forward(obs, action)};
}

torch::Tensor TwinQ::q1(const torch::Tensor& obs, const torch::Tensor& action) {
    return q1_->forward(obs, action);
}

std::vector<torch::Tensor> TwinQ::parameters() const {
    std::vector<torch::Tensor> params = q1_->parameters();
    for (auto& p : q2_->parameters()) params.push_back(p);
    return params;
}

void TwinQ::set_q1_requires_grad(bool requires_grad) {
    for (auto& p : q1_->parameters()) p.set_requires_grad(requires_grad);
}

void TwinQ::soft_update(double tau) {
    acerac::soft_update(*q1_target_, *q1_, tau);
    acerac::soft_update(*q2_target_, *q2_, tau);
}

void TwinQ::state(StateArchive& state, bool read_bare_mlp_keys) {
    const std::string old_level = read_bare_mlp_keys ? "mlp." : "";
    state.module("q1", *q1_, old_level);
    state.module("q2", *q2_, old_level);
    state.module("q1_target", *q1_target_, old_level);
    state.module("q2_target", *q2_target_, old_level);
}

}  // namespace acerac
