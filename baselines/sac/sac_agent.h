// Entry point of the SAC baseline for experiments/registrations.cpp, which registers every
// algorithm whose <algo>_agent.h exists; the algorithm itself is sac.h / sac.cpp.
#pragma once

#include "baselines/sac/sac.h"
