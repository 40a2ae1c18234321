// Validation helpers for the options structs: a bad value throws std::invalid_argument whose
// one-line message names the flag (--kebab-case), the rule and the value given.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "acerac/core/base/strings.h"

namespace acerac::option_checks {

[[noreturn]] inline void bad_flag(const char* name, const std::string& value,
                                  const std::string& rule) {
    throw std::invalid_argument("--" + kebab(name) + " " + rule + " (got " + value + ")");
}
inline void require_positive(const char* name, double v) {
    if (!(v > 0)) bad_flag(name, format_double(v), "must be > 0");
}
inline void require_positive_finite(const char* name, double v) {
    if (!(v > 0 && std::isfinite(v))) bad_flag(name, format_double(v), "must be > 0 and finite");
}
inline void require_non_negative(const char* name, double v) {
    if (!(v >= 0)) bad_flag(name, format_double(v), "must be >= 0");
}
inline void require_unit(const char* name, double v) {
    if (!(v >= 0 && v <= 1)) bad_flag(name, format_double(v), "must be in [0, 1]");
}
inline void require_at_least(const char* name, int64_t v, int64_t min) {
    if (v < min) bad_flag(name, std::to_string(v), "must be >= " + std::to_string(min));
}
inline void require_at_most(const char* name, int64_t v, int64_t max) {
    if (v > max) bad_flag(name, std::to_string(v), "must be <= " + std::to_string(max));
}
// A network's --hidden sizes (one layer at least, each >= 1) and --activation (relu or tanh).
inline void require_network(const std::vector<int64_t>& hidden, const std::string& activation) {
    if (hidden.empty()) bad_flag("hidden", "empty", "needs at least one layer");
    for (int64_t h : hidden) require_at_least("hidden", h, 1);
    if (activation != "relu" && activation != "tanh") {
        bad_flag("activation", "'" + activation + "'", "must be relu or tanh");
    }
}

// The options, validated: for an agent constructor's initialiser list, so a bad value is
// reported before any network or buffer is built.
template <typename Options>
const Options& validated(const Options& options) {
    options.validate();
    return options;
}

}  // namespace acerac::option_checks
