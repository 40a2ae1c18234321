// Deterministic evaluation: the policy's mean on its own envs, one episode per env slot.
#pragma once

#include <cstdint>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/env/vec_env.h"
#include "acerac/core/run/smoothness.h"

namespace acerac {

struct EvalResult {
    double return_mean = 0, return_std = 0, length_mean = 0;
    SmoothnessStats smoothness;  // of the deterministic policy's actions, length-weighted
    std::vector<double> returns;
    std::vector<double> lengths;
};

// Runs `episodes` deterministic episodes on env (one per env slot; env.num_envs() >= episodes),
// seeding env i with seed + i; the agent's exploration state is untouched. return_std is the
// population standard deviation (divides by episodes), as the authors' results files.
EvalResult evaluate(Agent& agent, VecEnv& env, int episodes, uint64_t seed,
                    double smoothness_cutoff_hz = 5.0);

}  // namespace acerac
