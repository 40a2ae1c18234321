// What an options struct's check() (its rules between fields) uses: a bad value throws
// std::invalid_argument whose one-line message names the flag (--kebab-case), the rule and the
// value given, as the rules of single fields do (acerac::Rule, agent/options.h).
#pragma once

#include <stdexcept>
#include <string>

#include "acerac/core/base/strings.h"

namespace acerac::option_checks {

[[noreturn]] inline void bad_flag(const char* name, const std::string& value,
                                  const std::string& rule) {
    throw std::invalid_argument("--" + kebab(name) + " " + rule + " (got " + value + ")");
}

// The options, validated: for an agent constructor's initialiser list, so a bad value is
// reported before any network or buffer is built.
template <typename Options>
const Options& validated(const Options& options) {
    options.validate();
    return options;
}

}  // namespace acerac::option_checks
