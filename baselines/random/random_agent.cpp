#include "baselines/random/random_agent.h"

#include <torch/torch.h>

namespace acerac::baselines {

RandomAgent::RandomAgent(const AgentContext& context, const RandomOptions&)
    : act_dim_(context.spec.act_dim), generator_(at::detail::createCPUGenerator(context.seed)) {}

torch::Tensor RandomAgent::act(const torch::Tensor& obs, const torch::Tensor&, ActMode) {
    // Uniform in [-1, 1]^d in both modes: a random policy has no mean worth evaluating apart.
    return torch::rand({obs.size(0), act_dim_}, generator_, torch::kFloat32) * 2.0 - 1.0;
}

void RandomAgent::save(torch::serialize::OutputArchive& archive) const {
    archive.write("rng", generator_.get_state());
}

void RandomAgent::load(torch::serialize::InputArchive& archive) {
    torch::Tensor state;
    archive.read("rng", state);
    generator_.set_state(state);
}

}  // namespace acerac::baselines
