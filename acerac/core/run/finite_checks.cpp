#include "acerac/core/run/finite_checks.h"

#include <cmath>
#include <string>

#include "acerac/core/base/run_failure.h"
#include "acerac/core/base/strings.h"

namespace acerac {

namespace {

std::string stops(bool checkpointed) {
    return checkpointed ? "the run stops, its last checkpoint is kept"
                        : "the run stops (it has written no checkpoint yet)";
}

// Rows [N, width] of float32; the first non-finite value names env, field and component.
void check_rows(const torch::Tensor& rows, const char* field, int64_t step, bool checkpointed) {
    const torch::Tensor t = rows.contiguous();  // no copy when it already is
    const int64_t n = t.size(0), width = t.dim() > 1 ? t.size(1) : 1;
    const float* v = t.data_ptr<float>();
    for (int64_t i = 0; i < n; ++i) {
        for (int64_t j = 0; j < width; ++j) {
            const float x = v[i * width + j];
            if (std::isfinite(x)) continue;
            const std::string name =
                t.dim() > 1 ? std::string(field) + "[" + std::to_string(j) + "]" : field;
            const int64_t at = step - n + i + 1;
            throw RunFailure("non-finite " + name + " (" + format_double(x) + ") of env " +
                             std::to_string(i) + " at step " + std::to_string(at) + ": " +
                             stops(checkpointed));
        }
    }
}

}  // namespace

void require_finite_batch(const StepBatch& batch, int64_t step, bool checkpointed) {
    // s_t first: a reset's observation is only ever seen there.
    check_rows(batch.obs, "observation", step, checkpointed);
    check_rows(batch.action, "action", step, checkpointed);
    check_rows(batch.reward, "reward", step, checkpointed);
    check_rows(batch.next_obs, "next observation", step, checkpointed);
}

void require_finite_metrics(const Metrics& metrics, int64_t step, bool checkpointed) {
    for (const auto& [name, value] : metrics.values) {
        if (std::isfinite(value)) continue;
        throw RunFailure("non-finite " + name + " (" + format_double(value) +
                         ") in the update at step " + std::to_string(step) + ": " +
                         stops(checkpointed));
    }
}

}  // namespace acerac
