// Entry point of the ACER baseline for experiments/registrations.cpp, which registers every
// algorithm whose <algo>_agent.h exists; the algorithm itself is acer.h / acer.cpp.
#pragma once

#include "baselines/acer/acer.h"
