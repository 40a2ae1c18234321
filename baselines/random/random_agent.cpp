#include "baselines/random/random_agent.h"

#include <torch/torch.h>

#include "acerac/core/archive/state_archive.h"

namespace acerac::random {

RandomAgent::RandomAgent(const AgentContext& context, const RandomOptions&)
    : act_dim_(context.spec.act_dim),
      evaluation_seed_(derive_seed(context.seed, SeedStream::kSampling)),
      generator_(make_generator(context.seed, SeedStream::kExploration)) {}

torch::Tensor RandomAgent::act(const torch::Tensor& obs, const torch::Tensor&, ActMode mode) {
    // Uniform in [-1, 1]^d in both modes: a random policy has no mean worth evaluating apart.
    if (mode == ActMode::kExplore)
        return torch::rand({obs.size(0), act_dim_}, generator_, torch::kFloat32) * 2.0 - 1.0;
    // Evaluation must not touch the exploration stream (the Agent contract), so its action is a
    // fixed pseudo-random function of the observation: filming an evaluated episode replays it.
    const torch::Tensor rows = obs.to(torch::kFloat32).contiguous();
    torch::Tensor actions = torch::empty({obs.size(0), act_dim_}, torch::kFloat32);
    for (int64_t i = 0; i < rows.size(0); ++i) {
        const auto* bytes = static_cast<const unsigned char*>(rows[i].data_ptr());
        uint64_t hash = evaluation_seed_;
        for (int64_t b = 0; b < rows.size(1) * 4; ++b) hash = (hash ^ bytes[b]) * 0x100000001B3ULL;
        torch::Generator generator = make_generator(hash, SeedStream::kExploration);
        actions[i] = torch::rand({act_dim_}, generator, torch::kFloat32) * 2.0 - 1.0;
    }
    return actions;
}

void RandomAgent::save(TensorArchive& archive) const {
    archive.write("rng/exploration", generator_.get_state());
}

void RandomAgent::load(const TensorArchive& archive) {
    StateArchive::reader(archive).generator("rng/exploration", generator_);
}

ACERAC_REGISTER_AGENT("random", RandomAgent, RandomOptions, "uniform random actions (no learning)");

}  // namespace acerac::random
