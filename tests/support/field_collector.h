// Collects what an options struct's fields declare (name, help, time meaning, rule, old names),
// through the same OptionVisitor the CLI and the config files use.
#pragma once

#include <string>
#include <vector>

#include "acerac/core/agent/options.h"

namespace acerac::testing {

struct FieldCollector : OptionVisitor {
    std::vector<FieldInfo> fields;
    void field(const FieldInfo& f, double&) override { fields.push_back(f); }
    void field(const FieldInfo& f, int64_t&) override { fields.push_back(f); }
    void field(const FieldInfo& f, bool&) override { fields.push_back(f); }
    void field(const FieldInfo& f, std::string&) override { fields.push_back(f); }
    void field(const FieldInfo& f, std::vector<int64_t>&) override { fields.push_back(f); }
};

}  // namespace acerac::testing
