// Seeding: one run seed drives every random number. An agent draws from separate streams derived
// from its AgentContext::seed (docs/glossary.md#seeding), so adding draws to one stream (say,
// more exploration noise) never shifts another (the replay sampling).
#pragma once

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/core/Generator.h>
#include <torch/types.h>

#include <cstdint>
#include <mutex>

namespace acerac {

enum class SeedStream : uint64_t {
    kParameters = 1,   // initial network weights
    kExploration = 2,  // behaviour noise, warm-up actions
    kSampling = 3,     // replay minibatches, shuffles, trajectory lengths
};

// The seed of one stream: SplitMix64 of (seed, stream), so nearby run seeds give unrelated
// streams.
inline uint64_t derive_seed(uint64_t seed, SeedStream stream) {
    uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (static_cast<uint64_t>(stream) + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

inline torch::Generator make_generator(uint64_t seed, SeedStream stream) {
    return at::detail::createCPUGenerator(derive_seed(seed, stream));
}

// LibTorch's layer initialisers draw from the global CPU generator. Seeding it for the duration
// of an agent's construction makes the networks a function of the seed alone, and restoring it
// afterwards leaves the caller's random stream untouched.
class ScopedGlobalSeed {
  public:
    explicit ScopedGlobalSeed(uint64_t seed) : gen_(at::detail::getDefaultCPUGenerator()) {
        std::lock_guard<std::mutex> lock(gen_.mutex());
        saved_ = gen_.get_state();
        gen_.set_current_seed(seed);
    }
    ~ScopedGlobalSeed() {
        std::lock_guard<std::mutex> lock(gen_.mutex());
        gen_.set_state(saved_);
    }
    ScopedGlobalSeed(const ScopedGlobalSeed&) = delete;
    ScopedGlobalSeed& operator=(const ScopedGlobalSeed&) = delete;

  private:
    at::Generator gen_;
    torch::Tensor saved_;
};

}  // namespace acerac
