// Entry point of the PPO baseline for experiments/registrations.cpp, which registers every
// algorithm whose <algo>_agent.h exists; the algorithm itself is ppo.h / ppo.cpp.
#pragma once

#include "baselines/ppo/ppo.h"
