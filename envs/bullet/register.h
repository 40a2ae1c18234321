// Registers the PyBullet locomotion envs (Hopper, Walker2D, HalfCheetah, Ant; PyBullet's ids
// as aliases).
#pragma once

#include "acerac/core/env/env_registry.h"

namespace acerac::envs {

void register_bullet_envs(acerac::EnvRegistry& registry);

}  // namespace acerac::envs
