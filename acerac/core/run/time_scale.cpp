#include "acerac/core/run/time_scale.h"

#include <cmath>
#include <stdexcept>

#include "acerac/core/base/strings.h"

namespace acerac {

int checked_time_scale(int64_t k) {
    if (k < 1 || k > kMaxTimeScale) {
        throw std::invalid_argument("--time-scale must be in [1, " + std::to_string(kMaxTimeScale) +
                                    "] (got " + std::to_string(k) + ")");
    }
    return static_cast<int>(k);
}

double rescale_value(double value, TimeMeaning meaning, int64_t k) {
    switch (meaning) {
        case TimeMeaning::kNone:
            return value;
        case TimeMeaning::kStepCount:
            return value * static_cast<double>(k);
        case TimeMeaning::kDiscount:          // per-step discount: the same per second
        case TimeMeaning::kNoiseCorrelation:  // per-step correlation: the same per second
            return std::pow(value, 1.0 / static_cast<double>(k));
        case TimeMeaning::kTraceDecay:  // 1 - λ is a per-step rate: K steps share it
            return 1.0 - (1.0 - value) / static_cast<double>(k);
    }
    return value;
}

int64_t rescale_value(int64_t value, TimeMeaning meaning, int64_t k) {
    if (meaning == TimeMeaning::kNone) return value;
    if (meaning == TimeMeaning::kStepCount) {
        int64_t scaled = 0;
        if (__builtin_mul_overflow(value, k, &scaled)) {
            throw std::overflow_error(std::to_string(value) + " x " + std::to_string(k) +
                                      " is beyond int64");
        }
        return scaled;
    }
    throw std::logic_error(std::string("an integer option cannot mean a ") + to_string(meaning));
}

void TimeScaleRescaler::field(const FieldInfo& info, double& v) {
    if (!keep_.count(info.name)) v = rescale_value(v, info.time, k_);
}

void TimeScaleRescaler::field(const FieldInfo& info, int64_t& v) {
    if (!keep_.count(info.name)) v = rescaled_count(info, v);
}

void TimeScaleRescaler::field(const FieldInfo& info, std::vector<int64_t>& v) {
    if (keep_.count(info.name)) return;
    for (auto& x : v) x = rescaled_count(info, x);
}

int64_t TimeScaleRescaler::rescaled_count(const FieldInfo& info, int64_t v) const {
    try {
        return rescale_value(v, info.time, k_);
    } catch (const std::overflow_error&) {
        throw std::invalid_argument(
            "--" + kebab(info.name) + " " + std::to_string(v) + " is too large for --time-scale " +
            std::to_string(k_) + " (the " + to_string(info.time) + " becomes " + std::to_string(v) +
            " x " + std::to_string(k_) + ", beyond int64)");
    }
}

}  // namespace acerac
