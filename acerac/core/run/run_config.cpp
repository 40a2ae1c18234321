#include "acerac/core/run/run_config.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <stdexcept>

#include "acerac/core/agent/agent.h"
#include "acerac/core/base/install_dirs.h"
#include "acerac/core/base/strings.h"
#include "acerac/core/env/env_registry.h"
#include "acerac/core/run/trainer.h"

namespace fs = std::filesystem;

namespace acerac {

namespace {

bool decimal(const std::string& text) {
    const size_t from = (!text.empty() && (text[0] == '-' || text[0] == '+')) ? 1 : 0;
    if (from == text.size()) return false;
    for (size_t i = from; i < text.size(); ++i)
        if (text[i] < '0' || text[i] > '9') return false;
    return true;
}

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// 1 true, 0 false, -1 not a boolean.
int boolean_of(const std::string& text) {
    const std::string t = lower(text);
    if (t.size() == 1) {
        const char c = t[0];
        if (c >= '1' && c <= '9') return 1;
        if (c == '0' || c == 'f' || c == 'n' || c == '-') return 0;
        if (c == 't' || c == 'y' || c == '+') return 1;
        return -1;
    }
    if (t == "true" || t == "on" || t == "yes" || t == "enable") return 1;
    if (t == "false" || t == "off" || t == "no" || t == "disable") return 0;
    if (!decimal(t)) return -1;
    if (t[0] == '-') return 0;  // negative, however large
    return t.find_first_not_of("+0") != std::string::npos ? 1 : 0;
}

}  // namespace

std::string integer_problem(const std::string& text) {
    if (!decimal(text)) return "'" + text + "' is not an integer";
    errno = 0;
    (void)std::strtoll(text.c_str(), nullptr, 10);
    if (errno == ERANGE) {
        return "'" + text + "' is out of range (" +
               (text[0] == '-' ? "at least " + std::to_string(std::numeric_limits<int64_t>::min())
                               : "at most " + std::to_string(std::numeric_limits<int64_t>::max())) +
               ")";
    }
    return "";
}

std::string number_problem(const std::string& text) {
    char* end = nullptr;
    if (!text.empty()) (void)std::strtold(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size()) return "'" + text + "' is not a number";
    return "";
}

std::string boolean_problem(const std::string& text) {
    return boolean_of(text) < 0 ? "'" + text + "' is not true or false" : "";
}

int64_t integer_value(const std::string& text) {
    const std::string problem = integer_problem(text);
    if (!problem.empty()) throw std::invalid_argument(problem);
    return std::strtoll(text.c_str(), nullptr, 10);
}

double number_value(const std::string& text) {
    const std::string problem = number_problem(text);
    if (!problem.empty()) throw std::invalid_argument(problem);
    // Through long double, as the command line reads a flag: the same text, the same double.
    return static_cast<double>(std::strtold(text.c_str(), nullptr));
}

bool boolean_value(const std::string& text) {
    const std::string problem = boolean_problem(text);
    if (!problem.empty()) throw std::invalid_argument(problem);
    return boolean_of(text) == 1;
}

namespace {

std::string snake(std::string name) {
    for (char& c : name)
        if (c == '-') c = '_';
    return name;
}

// The field names of the options a run reads.
class FieldNames : public OptionVisitor {
  public:
    std::set<std::string> names;
    void field(const FieldInfo& f, double&) override { names.insert(f.name); }
    void field(const FieldInfo& f, int64_t&) override { names.insert(f.name); }
    void field(const FieldInfo& f, bool&) override { names.insert(f.name); }
    void field(const FieldInfo& f, std::string&) override { names.insert(f.name); }
    void field(const FieldInfo& f, std::vector<int64_t>&) override { names.insert(f.name); }
};

struct Assignment {
    const ConfigEntry* entry;
    std::string where;  // FILE:LINE
};

// Writes each assigned entry's values into its field.
class Assigner : public OptionVisitor {
  public:
    explicit Assigner(const std::map<std::string, Assignment>& assigned) : assigned_(assigned) {}
    void field(const FieldInfo& f, double& v) override { scalar(f, v, number_value); }
    void field(const FieldInfo& f, int64_t& v) override { scalar(f, v, integer_value); }
    void field(const FieldInfo& f, bool& v) override { scalar(f, v, boolean_value); }
    void field(const FieldInfo& f, std::string& v) override {
        scalar(f, v, [](const std::string& text) { return text; });
    }
    void field(const FieldInfo& f, std::vector<int64_t>& v) override {
        const Assignment* a = find(f);
        if (!a) return;
        std::vector<int64_t> values;
        for (const std::string& value : a->entry->values) {
            for (const std::string& element : split(value, ','))  // "1,,2" is 1,2 as a flag
                if (!element.empty()) values.push_back(read(*a, element, integer_value));
        }
        if (values.empty()) refuse(*a, "an empty list");
        v = std::move(values);
    }

  private:
    const Assignment* find(const FieldInfo& f) const {
        auto it = assigned_.find(f.name);
        return it == assigned_.end() ? nullptr : &it->second;
    }
    template <typename T, typename Parse>
    void scalar(const FieldInfo& f, T& v, Parse parse) {
        const Assignment* a = find(f);
        if (!a) return;
        if (a->entry->values.size() != 1) {
            refuse(*a,
                   "one value expected, not a list of " + std::to_string(a->entry->values.size()));
        }
        v = read(*a, a->entry->values.front(), parse);
    }
    template <typename Parse>
    static auto read(const Assignment& a, const std::string& text, Parse parse)
        -> decltype(parse(text)) {
        try {
            return parse(text);
        } catch (const std::invalid_argument& e) {
            refuse(a, e.what());
        }
    }
    [[noreturn]] static void refuse(const Assignment& a, const std::string& why) {
        throw std::invalid_argument(a.where + ": key '" + a.entry->key + "': bad value '" +
                                    join(a.entry->values, " ") + "' (" + why + ")");
    }
    const std::map<std::string, Assignment>& assigned_;
};

}  // namespace

AppliedConfig apply_config_files(const std::vector<ConfigFile>& files, const VisitAll& visit_all,
                                 const std::set<std::string>& keep,
                                 const std::set<std::string>& ignored) {
    FieldNames fields;
    RenameCollector renames;
    visit_all(fields);
    visit_all(renames);
    AppliedConfig applied;
    std::map<std::string, Assignment> assigned;  // field name → the entry that sets it
    for (const ConfigFile& file : files) {
        for (const ConfigEntry& entry : file.entries) {
            const std::string where = file.path + ":" + std::to_string(entry.line);
            const std::string written = snake(entry.key);
            const auto renamed = renames.renames.find(written);
            const std::string name = renamed == renames.renames.end() ? written : renamed->second;
            if (ignored.count(name)) continue;
            if (!fields.names.count(name))
                throw std::invalid_argument(where + ": unknown key '" + entry.key + "'");
            if (name != written) {
                applied.warnings.push_back(where + ": key '" + entry.key +
                                           "' is deprecated, use '" + kebab(name) + "'");
            }
            if (keep.count(name) || assigned.count(name)) continue;  // set with priority
            assigned.emplace(name, Assignment{&entry, where});
            applied.sources[name] = file.path;
        }
    }
    Assigner assigner(assigned);
    visit_all(assigner);
    return applied;
}

AppliedConfig apply_config_files(const std::vector<ConfigFile>& files, TrainOptions& options,
                                 AgentFactory& algorithm, const std::set<std::string>& keep) {
    return apply_config_files(
        files,
        [&](OptionVisitor& visitor) {
            visit_options(options, visitor);
            algorithm.visit(visitor);
        },
        keep);
}

namespace {

// $ACERAC_CONFIG_DIR/<algo> replaces the algorithm's own configs/ folder.
std::string config_dir(const std::string& algo) {
    const char* override_dir = std::getenv("ACERAC_CONFIG_DIR");
    const std::string source_dir = agent_registry().get(algo).config_dir;
    return override_dir ? std::string(override_dir) + "/" + algo
                        : shipped_data_dir("configs/" + algo, source_dir);
}

// The config sets of an algorithm that have a file for this env, for the error message.
std::vector<std::string> config_sets(const std::string& dir, const std::string& file) {
    std::vector<std::string> sets;
    std::error_code error;
    for (const auto& entry : fs::directory_iterator(dir, error)) {
        if (entry.is_directory() && fs::exists(entry.path() / file))
            sets.push_back(entry.path().filename().string());
    }
    std::sort(sets.begin(), sets.end());
    return sets;
}

}  // namespace

std::string per_env_defaults_path(const std::string& algo, const std::string& env,
                                  const std::string& config_set) {
    const std::string env_name = env_registry().get(env).name;
    const std::string algo_name = agent_registry().get(algo).name;
    const std::string file = env_name + ".ini";
    const std::string dir = config_dir(algo_name);
    if (config_set.empty()) {
        const std::string path = dir + "/" + file;
        return fs::exists(path) ? path : "";
    }
    // A named set must exist for this env: falling back to the defaults would run other settings
    // than the ones asked for.
    const std::string path = dir + "/" + config_set + "/" + file;
    if (fs::exists(path)) return path;
    const auto sets = config_sets(dir, file);
    throw std::invalid_argument("--config-set '" + config_set + "': " + algo_name + " has no " +
                                config_set + "/" + file + " (sets for " + env_name + ": " +
                                (sets.empty() ? "none" : join(sets, ", ")) + ")");
}

}  // namespace acerac
