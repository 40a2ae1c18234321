// Non-finite numbers stop a run where they appear (docs/training.md#non-finite-numbers): a NaN or
// an infinity from an env (a physics blow-up) or from an update (a diverging loss, an exploding
// gradient) would otherwise spread silently through the replay and the networks, and into the
// checkpoint that a resume would continue from.
#pragma once

#include <cstdint>

#include "acerac/core/agent/metrics.h"
#include "acerac/core/env/vec_env.h"

namespace acerac {

// Every observation (s_t and s_{t+1}), action and reward of the batch is finite; else throws
// RunFailure "non-finite FIELD (VALUE) of env I at step S: ...". `step` is the run's step
// counter after the batch (env i's transition is step - N + i + 1 of the run). The message ends
// with what is kept: the last checkpoint, or none when `checkpointed` is false.
void require_finite_batch(const StepBatch& batch, int64_t step, bool checkpointed);

// Every metric of an update (losses, gradient norms, diagnostics) is finite; else throws
// RunFailure "non-finite METRIC (VALUE) in the update at step S: ...".
void require_finite_metrics(const Metrics& metrics, int64_t step, bool checkpointed);

}  // namespace acerac
