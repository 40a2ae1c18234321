// Options structs ↔ the command line and config files: flags, config keys (old names accepted
// with a deprecation warning), the resolved config.ini a run folder records.
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <set>
#include <string>

#include "acerac/core/agent/options.h"
#include "acerac/core/base/config_file.h"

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

// "memory_size" or "memory-size" → "buffer-size" when renamed, else the key in kebab-case.
std::string current_key(const std::string& key, const std::map<std::string, std::string>& renames);

// Sets every option of cmd that the command line left unset from the config file. Throws
// std::invalid_argument naming the file, line and key for unknown keys and bad values. Old keys
// print one deprecation line on stderr. `ignored`: keys read elsewhere (e.g. algo, env). When
// sources is given, records which file set each key.
void apply_config(CLI::App* cmd, const ConfigFile& file,
                  const std::map<std::string, std::string>& renames,
                  const std::set<std::string>& ignored = {},
                  std::map<std::string, std::string>* sources = nullptr);

// Every integer option of app and its subcommands (CLI11's INT type) accepts plain decimal
// integers within int64 only, on the command line and in config files alike: CLI11 2.1 reads
// them with strtoll in base 0, so an out-of-range value silently became 9223372036854775807 and
// "010" was octal. A value of a narrower type is range-checked by CLI11's own conversion.
void require_plain_integers(CLI::App& app);

// argv with deprecated flag names replaced by their current ones (one warning line each).
std::vector<std::string> rename_flags(const std::vector<std::string>& args,
                                      const std::map<std::string, std::string>& renames);

}  // namespace acerac::cli
