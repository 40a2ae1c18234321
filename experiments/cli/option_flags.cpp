#include "experiments/cli/option_flags.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include "acerac/core/base/strings.h"

namespace acerac::cli {

std::string CliBinder::kebab_name(const FieldInfo& f) { return kebab(f.name); }

std::string CliBinder::help(const FieldInfo& f) {
    std::string h = f.help;
    const std::string valid = f.rule.describe();
    if (!valid.empty()) h += " [valid: " + valid + "]";
    if (f.time != TimeMeaning::kNone) h += " [time: " + std::string(to_string(f.time)) + "]";
    return h;
}

void CliBinder::field(const FieldInfo& f, std::vector<int64_t>& v) {
    app_->add_option("--" + kebab_name(f), v, help(f))
        ->delimiter(',')
        ->capture_default_str()
        ->group(group_);
}

namespace {

std::string snake(std::string name) {
    for (char& c : name)
        if (c == '-') c = '_';
    return name;
}

}  // namespace

std::set<std::string> explicit_fields(const CLI::App& cmd) {
    std::set<std::string> names;
    for (const CLI::Option* opt : cmd.get_options()) {
        if (opt->count() > 0 && !opt->get_lnames().empty())
            names.insert(snake(opt->get_lnames().front()));
    }
    return names;
}

std::string current_key(const std::string& key, const std::map<std::string, std::string>& renames) {
    auto it = renames.find(snake(key));
    return kebab(it == renames.end() ? snake(key) : it->second);
}

void apply_config(CLI::App* cmd, const ConfigFile& file,
                  const std::map<std::string, std::string>& renames,
                  const std::set<std::string>& ignored,
                  std::map<std::string, std::string>* sources) {
    for (const ConfigEntry& entry : file.entries) {
        const std::string where = file.path + ":" + std::to_string(entry.line);
        const std::string key = current_key(entry.key, renames);
        if (ignored.count(key)) continue;
        if (key != kebab(snake(entry.key))) {
            std::fprintf(stderr, "warning: %s: key '%s' is deprecated, use '%s'\n", where.c_str(),
                         entry.key.c_str(), key.c_str());
        }
        CLI::Option* opt = cmd->get_option_no_throw("--" + key);
        if (opt == nullptr || !opt->get_configurable()) {
            throw std::invalid_argument(where + ": unknown key '" + entry.key + "'");
        }
        if (opt->count() > 0) continue;  // given on the command line: the flag wins
        try {
            opt->add_result(entry.values);
            opt->run_callback();
            if (sources) (*sources)[key] = file.path;
        } catch (const CLI::Error& e) {
            throw std::invalid_argument(where + ": key '" + entry.key + "': bad value '" +
                                        join(entry.values, " ") + "' (" + e.what() + ")");
        }
    }
}

namespace {

// "" when text is a decimal integer in int64's range, else why not.
std::string integer_problem(const std::string& text) {
    size_t digits_from = (!text.empty() && (text[0] == '-' || text[0] == '+')) ? 1 : 0;
    if (digits_from == text.size()) return "'" + text + "' is not an integer";
    for (size_t i = digits_from; i < text.size(); ++i) {
        if (text[i] < '0' || text[i] > '9') return "'" + text + "' is not an integer";
    }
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

}  // namespace

void require_plain_integers(CLI::App& app) {
    static const CLI::Validator plain_integer(integer_problem, "", "plain integer");
    for (CLI::Option* opt : app.get_options()) {
        const std::string type = opt->get_type_name();
        if (type == "INT" || type.rfind("INT:", 0) == 0) opt->check(plain_integer);
    }
    for (CLI::App* sub : app.get_subcommands({})) require_plain_integers(*sub);
}

std::vector<std::string> rename_flags(const std::vector<std::string>& args,
                                      const std::map<std::string, std::string>& renames) {
    std::vector<std::string> out;
    for (const std::string& a : args) {
        if (a.rfind("--", 0) != 0) {
            out.push_back(a);
            continue;
        }
        const size_t eq = a.find('=');
        const std::string name = a.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
        auto it = renames.find(snake(name));
        if (it == renames.end()) {
            out.push_back(a);
            continue;
        }
        const std::string now = kebab(it->second);
        std::fprintf(stderr, "warning: --%s is deprecated, use --%s\n", name.c_str(), now.c_str());
        out.push_back("--" + now + (eq == std::string::npos ? "" : a.substr(eq)));
    }
    return out;
}

}  // namespace acerac::cli
