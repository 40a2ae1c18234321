// The multilayer perceptron every agent builds its networks from.
#pragma once

#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include <string>
#include <vector>

#include "acerac/core/agent/options.h"

namespace acerac {

// The hidden layers of an algorithm's networks, one options group for every agent:
// ACERAC_OPTION_GROUP(NetworkOptions, network, NetworkOptions().activation("relu")).
struct NetworkOptions {
    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(std::vector<int64_t>, hidden, (std::vector<int64_t>{256, 256}),
                  "hidden layer sizes of every network", kNone, Rule::layer_sizes());
    ACERAC_OPTION(std::string, activation, "tanh", "hidden activation", kNone,
                  Rule::one_of({"relu", "tanh"}));
    ACERAC_OPTIONS_END;
};

enum class Activation { kTanh, kRelu };
// "tanh" or "relu"; throws std::invalid_argument naming the value.
Activation parse_activation(const std::string& name);

struct MlpOptions {
    int64_t in = 0;
    int64_t out = 0;
    std::vector<int64_t> hidden = {256, 256};  // the paper: two hidden layers of 256
    Activation activation = Activation::kTanh;
    // Scale of the "normc" initialisation of every weight matrix (each output row ~ N(0, 1)
    // scaled to this L2 norm), biases zero, as the ACERAC authors; 0 keeps LibTorch's default.
    double normc_scale = 1.0;
    // Separate normc scale of the output layer (<0: same as normc_scale).
    double output_normc_scale = -1.0;
};

// An MLP of an agent's network options, with the initialisation its paper uses (normc scale; 0
// keeps LibTorch's default).
MlpOptions mlp_options(int64_t in, int64_t out, const NetworkOptions& network,
                       double normc_scale = 1.0, double output_normc_scale = -1.0);

// The output and the last hidden layer's activations it is computed from (gSDE's features).
struct MlpOutput {
    torch::Tensor output;    // [B, out]
    torch::Tensor features;  // [B, hidden.back()]
};

// Linear layers with activation between them and a linear output.
class MlpImpl : public torch::nn::Module {
  public:
    explicit MlpImpl(const MlpOptions& options);
    torch::Tensor forward(torch::Tensor x);
    MlpOutput forward_with_features(torch::Tensor x);
    int64_t feature_dim() const {  // the inputs themselves without hidden layers
        return options_.hidden.empty() ? options_.in : options_.hidden.back();
    }
    const MlpOptions& options() const { return options_; }

  private:
    torch::Tensor hidden(torch::Tensor x);  // through every hidden layer

    MlpOptions options_;
    std::vector<torch::nn::Linear> layers_;
};
TORCH_MODULE(Mlp);

// tanh(x + bias) with a hand-written backward: Debian's LibTorch tanh kernel is slow
// (docs/performance.md#fused-bias-and-tanh: ~0.8 ms per 1280x256), this fused version does one pass
// each way.
torch::Tensor fused_bias_tanh(const torch::Tensor& x, const torch::Tensor& bias);

// Q(s, a) of a critic MLP over concat(s, a) (SAC's and TD3's critics): shape [B].
torch::Tensor q_value(Mlp& critic, const torch::Tensor& obs, const torch::Tensor& action);

// Polyak averaging of a target network, target <- tau * online + (1 - tau) * target, parameter by
// parameter (SAC's and TD3's targets). Throws std::logic_error for networks of other layouts.
void soft_update(torch::nn::Module& target, const torch::nn::Module& online, double tau);
// Makes `target` a copy of `online` that learns only by soft_update (no gradients).
void init_target(torch::nn::Module& target, const torch::nn::Module& online);

}  // namespace acerac
