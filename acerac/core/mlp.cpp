#include "acerac/core/mlp.h"

#include <torch/torch.h>

#include <cmath>
#include <stdexcept>

namespace acerac {

Activation parse_activation(const std::string& name) {
    if (name == "tanh") return Activation::kTanh;
    if (name == "relu") return Activation::kRelu;
    throw std::invalid_argument("unknown activation '" + name + "' (choices: tanh, relu)");
}

namespace {

void normc_(torch::Tensor weight, double scale) {
    torch::NoGradGuard no_grad;
    auto w = torch::randn_like(weight);
    // weight is [out, in]: normalise each output unit's incoming weights.
    w *= scale / w.pow(2).sum(1, true).sqrt();
    weight.copy_(w);
}

// Single-threaded float loops; auto-vectorised at -O2/-O3. tanh via std::tanh is accurate; the
// gain is from fusing the bias add and avoiding LibTorch's slow kernel.
class FusedBiasTanh : public torch::autograd::Function<FusedBiasTanh> {
  public:
    static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x,
                                 const torch::Tensor& bias) {
        auto xc = x.contiguous();
        auto bc = bias.contiguous();
        auto y = torch::empty_like(xc);
        const int64_t rows = xc.size(0), cols = xc.size(1);
        const float* xp = xc.data_ptr<float>();
        const float* bp = bc.data_ptr<float>();
        float* yp = y.data_ptr<float>();
        for (int64_t r = 0; r < rows; ++r) {
            const float* xr = xp + r * cols;
            float* yr = yp + r * cols;
            for (int64_t c = 0; c < cols; ++c) yr[c] = std::tanh(xr[c] + bp[c]);
        }
        ctx->save_for_backward({y});
        return y;
    }
    static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::tensor_list grads) {
        auto y = ctx->get_saved_variables()[0];
        auto g = grads[0].contiguous();
        auto gx = torch::empty_like(g);
        const int64_t rows = g.size(0), cols = g.size(1);
        const float* yp = y.data_ptr<float>();
        const float* gp = g.data_ptr<float>();
        float* op = gx.data_ptr<float>();
        for (int64_t i = 0; i < rows * cols; ++i) op[i] = gp[i] * (1.0f - yp[i] * yp[i]);
        return {gx, gx.sum(0)};
    }
};

}  // namespace

torch::Tensor fused_bias_tanh(const torch::Tensor& x, const torch::Tensor& bias) {
    if (x.dim() != 2 || x.scalar_type() != torch::kFloat32) {
        return torch::tanh(x + bias);  // general fallback
    }
    return FusedBiasTanh::apply(x, bias);
}

MlpImpl::MlpImpl(const MlpOptions& options) : options_(options) {
    if (options.in < 1 || options.out < 1) throw std::invalid_argument("MLP needs in, out >= 1");
    int64_t width = options.in;
    std::vector<int64_t> sizes = options.hidden;
    sizes.push_back(options.out);
    for (size_t i = 0; i < sizes.size(); ++i) {
        if (sizes[i] < 1) throw std::invalid_argument("MLP layer sizes must be >= 1");
        auto layer = register_module("fc" + std::to_string(i),
                                     torch::nn::Linear(torch::nn::LinearOptions(width, sizes[i])));
        const bool last = i + 1 == sizes.size();
        const double scale = last && options.output_normc_scale >= 0 ? options.output_normc_scale
                                                                     : options.normc_scale;
        if (scale > 0) {
            normc_(layer->weight, scale);
            torch::NoGradGuard no_grad;
            layer->bias.zero_();
        }
        layers_.push_back(layer);
        width = sizes[i];
    }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
    const bool batched_2d = x.dim() == 2;
    for (size_t i = 0; i + 1 < layers_.size(); ++i) {
        auto& l = layers_[i];
        if (options_.activation == Activation::kTanh && batched_2d) {
            x = fused_bias_tanh(torch::mm(x, l->weight.t()), l->bias);
        } else if (options_.activation == Activation::kTanh) {
            x = torch::tanh(l->forward(x));
        } else {
            x = torch::relu(l->forward(x));
        }
    }
    return layers_.back()->forward(x);
}

}  // namespace acerac
