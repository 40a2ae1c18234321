// Fills the env and agent registries with everything built into the acerac binary.
#pragma once

namespace acerac {
void register_builtin();
}
