#include "acerac/core/run/config_writer.h"

#include "acerac/core/base/strings.h"

namespace acerac {

void ConfigWriter::line(const FieldInfo& f, const std::string& value) {
    out_ += "# " + f.help;
    if (f.time != TimeMeaning::kNone) out_ += " [time: " + std::string(to_string(f.time)) + "]";
    out_ += "\n" + kebab(f.name) + " = " + value + "\n";
}

void ConfigWriter::field(const FieldInfo& f, double& v) { line(f, format_double(v)); }
void ConfigWriter::field(const FieldInfo& f, int64_t& v) { line(f, std::to_string(v)); }
void ConfigWriter::field(const FieldInfo& f, bool& v) { line(f, v ? "true" : "false"); }
void ConfigWriter::field(const FieldInfo& f, std::string& v) { line(f, "\"" + v + "\""); }
void ConfigWriter::field(const FieldInfo& f, std::vector<int64_t>& v) {
    std::vector<std::string> parts;
    for (auto x : v) parts.push_back(std::to_string(x));
    line(f, "[" + join(parts, ", ") + "]");
}

}  // namespace acerac
