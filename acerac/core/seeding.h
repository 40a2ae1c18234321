// Seeding helpers shared by the agents.
#pragma once

#include <ATen/CPUGeneratorImpl.h>
#include <ATen/core/Generator.h>
#include <torch/types.h>

#include <mutex>

namespace acerac {

// LibTorch's layer initialisers draw from the global CPU generator. Seeding it from the agent's
// seed for the duration of construction makes the networks a function of that seed alone, and
// restoring it afterwards leaves the caller's random stream untouched.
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
