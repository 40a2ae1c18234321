#include "acerac/core/agent/mlp.h"

#include <immintrin.h>
#include <torch/torch.h>

#include <Eigen/Core>
#include <cmath>
#include <stdexcept>

#include "acerac/core/base/memory_budget.h"
#include "acerac/core/base/strings.h"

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

// tanh(x + b) row by row. Eigen's rational tanh (clamp to ±7.9053, odd degree-13 over even
// degree-6 polynomial, max error ~3e-7). The build targets baseline x86-64 (SSE2), where Eigen's
// version takes ~1 ms per 1280x256 here (a std::tanh loop ~20 ms, LibTorch's kernel ~0.8 ms). The
// same polynomials in AVX2/FMA with a Newton-refined reciprocal take ~0.1 ms; they are used when
// the CPU has AVX2 and FMA (checked at run time), Eigen otherwise.
constexpr float kTanhClamp = 7.90531110763549805f;
constexpr float kTanhP[7] = {-2.76076847742355e-16f, 2.00018790482477e-13f, -8.60467152213735e-11f,
                             5.12229709037114e-08f,  1.48572235717979e-05f, 6.37261928875436e-04f,
                             4.89352455891786e-03f};
constexpr float kTanhQ[4] = {1.19825839466702e-06f, 1.18534705686654e-04f, 2.26843463243900e-03f,
                             4.89352518554385e-03f};

void bias_tanh_eigen(const float* xp, const float* bp, float* yp, int64_t rows, int64_t cols) {
    using RowMajor = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    Eigen::Map<const RowMajor> xm(xp, rows, cols);
    Eigen::Map<const Eigen::Array<float, 1, Eigen::Dynamic>> bm(bp, cols);
    Eigen::Map<RowMajor> ym(yp, rows, cols);
    ym = (xm.rowwise() + bm).tanh();
}

__attribute__((target("avx2,fma"))) void bias_tanh_avx2(const float* xp, const float* bp, float* yp,
                                                        int64_t rows, int64_t cols) {
    const __m256 hi = _mm256_set1_ps(kTanhClamp), lo = _mm256_set1_ps(-kTanhClamp);
    const __m256 two = _mm256_set1_ps(2.0f);
    const int64_t vec_cols = cols - cols % 8;
    for (int64_t r = 0; r < rows; ++r) {
        const float* xr = xp + r * cols;
        float* yr = yp + r * cols;
        for (int64_t c = 0; c < vec_cols; c += 8) {
            __m256 v = _mm256_add_ps(_mm256_loadu_ps(xr + c), _mm256_loadu_ps(bp + c));
            v = _mm256_min_ps(_mm256_max_ps(v, lo), hi);
            const __m256 x2 = _mm256_mul_ps(v, v);
            __m256 p = _mm256_set1_ps(kTanhP[0]);
            for (int i = 1; i < 7; ++i) p = _mm256_fmadd_ps(p, x2, _mm256_set1_ps(kTanhP[i]));
            p = _mm256_mul_ps(p, v);
            __m256 q = _mm256_set1_ps(kTanhQ[0]);
            for (int i = 1; i < 4; ++i) q = _mm256_fmadd_ps(q, x2, _mm256_set1_ps(kTanhQ[i]));
            __m256 inv = _mm256_rcp_ps(q);  // ~12 bits, then one Newton step: ~23 bits
            inv = _mm256_mul_ps(inv, _mm256_fnmadd_ps(q, inv, two));
            _mm256_storeu_ps(yr + c, _mm256_mul_ps(p, inv));
        }
        if (vec_cols < cols) {
            bias_tanh_eigen(xr + vec_cols, bp + vec_cols, yr + vec_cols, 1, cols - vec_cols);
        }
    }
}

void bias_tanh(const float* xp, const float* bp, float* yp, int64_t rows, int64_t cols) {
    static const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    if (avx2) {
        bias_tanh_avx2(xp, bp, yp, rows, cols);
    } else {
        bias_tanh_eigen(xp, bp, yp, rows, cols);
    }
}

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
        bias_tanh(xp, bp, yp, rows, cols);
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
        Eigen::Map<const Eigen::ArrayXf> ym(yp, rows * cols), gm(gp, rows * cols);
        Eigen::Map<Eigen::ArrayXf> om(op, rows * cols);
        om = gm * (1.0f - ym.square());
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

MlpOptions mlp_options(int64_t in, int64_t out, const NetworkOptions& network, double normc_scale,
                       double output_normc_scale) {
    MlpOptions m;
    m.in = in;
    m.out = out;
    m.hidden = network.hidden();
    m.activation = parse_activation(network.activation());
    m.normc_scale = normc_scale;
    m.output_normc_scale = output_normc_scale;
    return m;
}

MlpImpl::MlpImpl(const MlpOptions& options) : options_(options) {
    if (options.in < 1 || options.out < 1) throw std::invalid_argument("MLP needs in, out >= 1");
    int64_t width = options.in;
    std::vector<int64_t> sizes = options.hidden;
    sizes.push_back(options.out);
    // Refuse absurd --hidden sizes before allocating: weights, gradients and Adam's two moments.
    double params = 0;
    std::string shape = std::to_string(options.in);
    for (size_t i = 0; i < sizes.size(); ++i) {
        if (sizes[i] < 1) throw std::invalid_argument("MLP layer sizes must be >= 1");
        params += (static_cast<double>(i ? sizes[i - 1] : options.in) + 1) * sizes[i];
        shape += "-" + std::to_string(sizes[i]);
    }
    require_memory(params * 4 * sizeof(float), "a network " + shape + " (--hidden)",
                   format_double(params) + " parameters x 16 B: weights, gradients, Adam moments");
    for (size_t i = 0; i < sizes.size(); ++i) {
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

torch::Tensor MlpImpl::hidden(torch::Tensor x) {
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
    return x;
}

torch::Tensor MlpImpl::forward(torch::Tensor x) { return layers_.back()->forward(hidden(x)); }

MlpOutput MlpImpl::forward_with_features(torch::Tensor x) {
    torch::Tensor features = hidden(x);
    return {layers_.back()->forward(features), features};
}

torch::Tensor q_value(Mlp& critic, const torch::Tensor& obs, const torch::Tensor& action) {
    return critic->forward(torch::cat({obs, action}, 1)).squeeze(1);
}

void soft_update(torch::nn::Module& target, const torch::nn::Module& online, double tau) {
    torch::NoGradGuard no_grad;
    auto t = target.parameters();
    auto o = online.parameters();
    if (t.size() != o.size()) throw std::logic_error("soft_update: different architectures");
    for (size_t i = 0; i < t.size(); ++i) t[i].lerp_(o[i], tau);
}

void init_target(torch::nn::Module& target, const torch::nn::Module& online) {
    soft_update(target, online, 1.0);
    for (auto& p : target.parameters()) p.set_requires_grad(false);
}

}  // namespace acerac
