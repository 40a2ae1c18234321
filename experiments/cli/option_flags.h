// Options structs ↔ the command line: flags (old names accepted with a deprecation warning), read
// by the rules config files are read by in the core (acerac/core/run/run_config.h).
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <set>
#include <string>

#include "acerac/core/agent/options.h"
#include "acerac/core/run/run_config.h"

namespace acerac::cli {

// Binds every field of an options struct to a --kebab-case flag in one option group.
class CliBinder : public OptionVisitor {
  public:
    CliBinder(CLI::App* app, std::string group) : app_(app), group_(std::move(group)) {}
    void field(const FieldInfo& f, double& v) override { bind(f, v); }
    void field(const FieldInfo& f, int64_t& v) override { bind(f, v); }
    void field(const FieldInfo& f, bool& v) override { bind(f, v); }
    void field(const FieldInfo& f, std::string& v) override { bind(f, v); }
    void field(const FieldInfo& f, std::vector<int64_t>& v) override;

  private:
    template <typename T>
    void bind(const FieldInfo& f, T& value) {
        app_->add_option("--" + kebab_name(f), value, help(f))
            ->capture_default_str()
            ->group(group_);
    }
    static std::string kebab_name(const FieldInfo& f);
    static std::string help(const FieldInfo& f);
    CLI::App* app_;
    std::string group_;
};

// The field names ("eval_every") of the options given as flags on this command line: the ones a
// --time-scale rescale keeps (TimeScaleRescaler), in train and rollout alike.
std::set<std::string> explicit_fields(const CLI::App& cmd);

// "memory_size" or "memory-size" → "buffer-size" when renamed, else the key in kebab-case.
std::string current_key(const std::string& key, const std::map<std::string, std::string>& renames);

// Every option of app and its subcommands reads its value by the rule a config file's value is
// read by (acerac/core/run/run_config.h): integers (CLI11's INT) plain decimal within int64,
// numbers (FLOAT) whole, booleans (BOOLEAN) from the same words. CLI11 2.1 alone read integers
// with strtoll in base 0, so an out-of-range value silently became 9223372036854775807 and "010"
// was octal, and took "12abc" for true.
void require_value_rules(CLI::App& app);

// argv with deprecated flag names replaced by their current ones (one warning line each).
std::vector<std::string> rename_flags(const std::vector<std::string>& args,
                                      const std::map<std::string, std::string>& renames);

}  // namespace acerac::cli
