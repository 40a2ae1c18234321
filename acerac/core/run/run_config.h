// Config files applied to a run's options (docs/training.md#config-files): the per-env defaults
// and config sets an algorithm ships, a --config file, a run's own config.ini. The values are read
// here exactly as the command line reads the same text as a flag (the CLI checks its flags with
// the same value rules), so a setting means one thing wherever it is written.
#pragma once

#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "acerac/core/agent/options.h"
#include "acerac/core/base/config_file.h"

namespace acerac {

// "" when text is a value of that kind, else why not ("'1.5' is not an integer"):
//  - integers are plain decimal within int64 (no octal "010", no silent saturation);
//  - numbers are what strtold reads whole (so "1e-3", "inf" and "nan" are numbers: the field's
//    rule decides whether it takes them), rounded to double;
//  - booleans are true/false, on/off, yes/no, enable/disable (any case), one of 0-9 t f y n + -,
//    or a decimal integer (non-zero is true).
std::string integer_problem(const std::string& text);
std::string number_problem(const std::string& text);
std::string boolean_problem(const std::string& text);
// The value of valid text (std::invalid_argument with the problem otherwise).
int64_t integer_value(const std::string& text);
double number_value(const std::string& text);
bool boolean_value(const std::string& text);

// Old option names (snake_case) → their current names, from the fields' declarations.
class RenameCollector : public OptionVisitor {
  public:
    std::map<std::string, std::string> renames;
    void field(const FieldInfo& f, double&) override { add(f); }
    void field(const FieldInfo& f, int64_t&) override { add(f); }
    void field(const FieldInfo& f, bool&) override { add(f); }
    void field(const FieldInfo& f, std::string&) override { add(f); }
    void field(const FieldInfo& f, std::vector<int64_t>&) override { add(f); }

  private:
    void add(const FieldInfo& f) {
        for (const auto& old : f.old_names) renames[old] = f.name;
    }
};

// Visits every options struct a run reads (the loop's, then the algorithm's).
using VisitAll = std::function<void(OptionVisitor&)>;

struct AppliedConfig {
    std::map<std::string, std::string> sources;  // field name → the file that set it
    std::vector<std::string> warnings;           // one line per deprecated key
};

// Sets every field that `keep` does not name (given on the command line) from the first of
// `files` that has its key (old names accepted); `ignored` keys are read elsewhere (algo, env).
// Throws std::invalid_argument "FILE:LINE: unknown key 'x'" or "FILE:LINE: key 'x': bad value
// 'v' (why)".
AppliedConfig apply_config_files(const std::vector<ConfigFile>& files, const VisitAll& visit_all,
                                 const std::set<std::string>& keep,
                                 const std::set<std::string>& ignored = {"algo", "env"});
// The same for a run's two structs: the loop's options and the algorithm's.
struct TrainOptions;
class AgentFactory;
AppliedConfig apply_config_files(const std::vector<ConfigFile>& files, TrainOptions& options,
                                 AgentFactory& algorithm, const std::set<std::string>& keep = {});

// The algorithm's per-env defaults for env: <configs>/<Env>.ini, or <configs>/<set>/<Env>.ini
// for a named set, where <configs> is $ACERAC_CONFIG_DIR/<algo> if set, else the algorithm's own
// configs/ folder (installed: <prefix>/share/acerac/configs/<algo>). "" when there is no default
// file; a named set without a file for env throws std::invalid_argument listing the sets it has.
std::string per_env_defaults_path(const std::string& algo, const std::string& env,
                                  const std::string& config_set);

}  // namespace acerac
