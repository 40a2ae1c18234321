// Mlp (layer sizes, output shape, normc initialisation) and the fused float32 bias+tanh against
// LibTorch's own tanh and autograd.
#include <torch/torch.h>

#include <catch2/catch.hpp>

#include "acerac/core/agent/mlp.h"

using acerac::Activation;
using acerac::Mlp;
using acerac::MlpOptions;

namespace {
MlpOptions options(int64_t in, int64_t out, std::vector<int64_t> hidden, double normc = 1.0,
                   double output_normc = -1.0) {
    MlpOptions o;
    o.in = in;
    o.out = out;
    o.hidden = std::move(hidden);
    o.normc_scale = normc;
    o.output_normc_scale = output_normc;
    return o;
}

std::vector<torch::nn::Linear> linears(Mlp& mlp) {
    std::vector<torch::nn::Linear> out;
    for (const auto& m : mlp->children()) {
        if (auto l = std::dynamic_pointer_cast<torch::nn::LinearImpl>(m)) out.emplace_back(l);
    }
    return out;
}
}  // namespace

TEST_CASE("Mlp has the hidden sizes asked for and outputs [N, out]", "[mlp]") {
    torch::manual_seed(0);
    Mlp mlp(options(5, 3, {7, 11}));
    auto layers = linears(mlp);
    REQUIRE(layers.size() == 3);
    CHECK(layers[0]->weight.sizes() == torch::IntArrayRef({7, 5}));
    CHECK(layers[1]->weight.sizes() == torch::IntArrayRef({11, 7}));
    CHECK(layers[2]->weight.sizes() == torch::IntArrayRef({3, 11}));
    CHECK(mlp->forward(torch::randn({4, 5})).sizes() == torch::IntArrayRef({4, 3}));
    // No hidden layer: one linear map.
    Mlp linear(options(5, 2, {}));
    CHECK(linears(linear).size() == 1);
    CHECK(linear->forward(torch::randn({6, 5})).sizes() == torch::IntArrayRef({6, 2}));
    CHECK_THROWS_AS(Mlp(options(0, 2, {4})), std::invalid_argument);
    CHECK_THROWS_AS(Mlp(options(3, 2, {4, 0})), std::invalid_argument);
}

TEST_CASE("Mlp forward is tanh and linear layers, by hand", "[mlp]") {
    torch::manual_seed(1);
    Mlp mlp(options(4, 2, {6, 5}, 0.0));  // LibTorch's default init: biases non-zero
    auto l = linears(mlp);
    auto x = torch::randn({9, 4});
    auto h = torch::tanh(torch::mm(x, l[0]->weight.t()) + l[0]->bias);
    h = torch::tanh(torch::mm(h, l[1]->weight.t()) + l[1]->bias);
    auto want = torch::mm(h, l[2]->weight.t()) + l[2]->bias;
    CHECK(torch::allclose(mlp->forward(x), want, 1e-5, 1e-6));
    // A single unbatched row takes the plain (unfused) path and agrees with the batched one.
    CHECK(torch::allclose(mlp->forward(x[3]), want[3], 1e-5, 1e-6));
    MlpOptions relu = options(4, 2, {6});
    relu.activation = Activation::kRelu;
    Mlp r(relu);
    auto lr = linears(r);
    auto want_relu =
        torch::mm(torch::relu(torch::mm(x, lr[0]->weight.t()) + lr[0]->bias), lr[1]->weight.t()) +
        lr[1]->bias;
    CHECK(torch::allclose(r->forward(x), want_relu, 1e-5, 1e-6));
}

TEST_CASE("normc: every unit's incoming weights have the scale as L2 norm, biases zero", "[mlp]") {
    torch::manual_seed(2);
    Mlp mlp(options(17, 4, {64, 32}, 1.0, 0.01));
    auto layers = linears(mlp);
    const std::vector<double> scales = {1.0, 1.0, 0.01};
    for (size_t i = 0; i < layers.size(); ++i) {
        INFO("layer " << i);
        // weight is [out, in]: row k holds unit k's incoming weights (a column of the authors'
        // [in, out] matrices).
        auto norms = layers[i]->weight.norm(2, {1});
        CHECK(torch::allclose(norms, torch::full_like(norms, scales[i]), 1e-5, 1e-7));
        CHECK(layers[i]->bias.abs().max().item<float>() == 0.0f);
        // Directions are random: not all weights equal in magnitude.
        CHECK(layers[i]->weight.abs().std().item<float>() > 0.0f);
    }
    // Scale 0 keeps LibTorch's default: uniform in ±1/sqrt(in), biases non-zero.
    Mlp plain(options(17, 4, {64}, 0.0));
    auto p = linears(plain);
    CHECK(p[0]->weight.abs().max().item<float>() <= 1.0f / std::sqrt(17.0f));
    CHECK(p[0]->bias.abs().max().item<float>() > 0.0f);
}

TEST_CASE("fused bias+tanh: forward and backward equal torch::tanh with autograd",
          "[mlp][fused_tanh]") {
    torch::manual_seed(3);
    // 13 columns: the vector path (8 at a time) and its scalar tail; 256: vector only. Inputs up
    // to ±12 cross the clamp at ±7.9.
    for (int64_t cols : {1, 13, 256}) {
        INFO("cols " << cols);
        auto x0 = torch::randn({37, cols}) * 4.0;
        auto b0 = torch::randn({cols});
        auto upstream = torch::randn({37, cols});

        auto x = x0.clone().requires_grad_(true);
        auto b = b0.clone().requires_grad_(true);
        auto y = acerac::fused_bias_tanh(x, b);
        (y * upstream).sum().backward();

        auto xr = x0.clone().requires_grad_(true);
        auto br = b0.clone().requires_grad_(true);
        auto yr = torch::tanh(xr + br);
        (yr * upstream).sum().backward();

        CHECK(y.scalar_type() == torch::kFloat32);
        CHECK((y - yr).abs().max().item<float>() < 2e-6f);
        CHECK((x.grad() - xr.grad()).abs().max().item<float>() < 1e-5f);
        CHECK((b.grad() - br.grad()).abs().max().item<float>() < 1e-4f);
        CHECK(y.abs().max().item<float>() <= 1.0f);
    }
    // Other dtypes and shapes take LibTorch's own path.
    auto xd = torch::randn({3, 4}, torch::kFloat64);
    auto bd = torch::randn({4}, torch::kFloat64);
    CHECK(torch::equal(acerac::fused_bias_tanh(xd, bd), torch::tanh(xd + bd)));
}
