// Precompiled for every LibTorch target (see acerac/CMakeLists.txt): parsing these headers once
// instead of per file is most of the build time.
#pragma once
#include <spdlog/spdlog.h>
#include <torch/torch.h>
