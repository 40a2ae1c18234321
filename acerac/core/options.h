// Options structs: one per algorithm, fields declared with LibTorch's TORCH_ARG (fluent setters,
// `name_` members), every field listed once in for_each_field(f) as f("name", name_, "help").
// That list is the single source for CLI flags (--kebab-name), config files and run folders.
#pragma once

#include <torch/arg.h>

#include <cstdint>
#include <string>
#include <vector>

namespace acerac {

// Receives the fields of an options struct. One overload per supported field type.
class OptionVisitor {
  public:
    virtual ~OptionVisitor() = default;
    virtual void field(const std::string& name, double& value, const std::string& help) = 0;
    virtual void field(const std::string& name, int64_t& value, const std::string& help) = 0;
    virtual void field(const std::string& name, bool& value, const std::string& help) = 0;
    virtual void field(const std::string& name, std::string& value, const std::string& help) = 0;
    virtual void field(const std::string& name, std::vector<int64_t>& value,
                       const std::string& help) = 0;
};

// Adapts an options struct's for_each_field to an OptionVisitor.
template <typename Options>
void visit_options(Options& options, OptionVisitor& visitor) {
    options.for_each_field(
        [&](const char* name, auto& value, const char* help) { visitor.field(name, value, help); });
}

}  // namespace acerac
