// Options structs: one per algorithm, fields declared with LibTorch's TORCH_ARG (fluent setters,
// `name_` members), every field listed once in for_each_field(f) as
//   f("name", name_, "help", TimeMeaning::kX [, {"old_name", ...}])
// That list is the single source for CLI flags (--kebab-name), config keys, run folders and the
// --time-scale rescaling (docs/glossary.md#time-meanings). Old names keep working in config files
// and flags, with a one-line deprecation warning.
#pragma once

#include <torch/arg.h>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>

namespace acerac {

// What an option means in time, so that `--time-scale K` (control step divided by K) can keep its
// real-time meaning: a count of env steps (×K), a per-step discount (γ → γ^(1/K)), a trace decay
// (λ → 1 − (1 − λ)/K), a per-step noise correlation (α → α^(1/K)), or nothing time-dependent.
enum class TimeMeaning { kNone, kStepCount, kDiscount, kTraceDecay, kNoiseCorrelation };

const char* to_string(TimeMeaning meaning);

// Everything an options field declares besides its value.
struct FieldInfo {
    std::string name;  // snake_case; the flag is --kebab-case
    std::string help;
    TimeMeaning time = TimeMeaning::kNone;
    std::vector<std::string> old_names;  // deprecated spellings, still accepted
};

// Receives the fields of an options struct. One overload per supported field type.
class OptionVisitor {
  public:
    virtual ~OptionVisitor() = default;
    virtual void field(const FieldInfo& info, double& value) = 0;
    virtual void field(const FieldInfo& info, int64_t& value) = 0;
    virtual void field(const FieldInfo& info, bool& value) = 0;
    virtual void field(const FieldInfo& info, std::string& value) = 0;
    virtual void field(const FieldInfo& info, std::vector<int64_t>& value) = 0;
};

// Adapts an options struct's for_each_field to an OptionVisitor. The time meaning is a required
// argument, so a field without one does not compile.
template <typename Options>
void visit_options(Options& options, OptionVisitor& visitor) {
    options.for_each_field([&](const char* name, auto& value, const char* help, TimeMeaning time,
                               std::initializer_list<const char*> old_names = {}) {
        FieldInfo info{name, help, time, {}};
        for (const char* old : old_names) info.old_names.emplace_back(old);
        visitor.field(info, value);
    });
}

}  // namespace acerac
