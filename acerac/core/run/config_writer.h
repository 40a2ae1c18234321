// The resolved options of a run as config.ini text: `key = value` lines, each preceded by its help
// text and time meaning, which `acerac train --config` reads back.
#pragma once

#include <string>
#include <vector>

#include "acerac/core/agent/options.h"

namespace acerac {

class ConfigWriter : public OptionVisitor {
  public:
    explicit ConfigWriter(std::string& out) : out_(out) {}
    void section(const std::string& title) { out_ += "\n# --- " + title + "\n"; }
    void field(const FieldInfo& f, double& v) override;
    void field(const FieldInfo& f, int64_t& v) override;
    void field(const FieldInfo& f, bool& v) override;
    void field(const FieldInfo& f, std::string& v) override;
    void field(const FieldInfo& f, std::vector<int64_t>& v) override;

  private:
    void line(const FieldInfo& f, const std::string& value);
    std::string& out_;
};

}  // namespace acerac
