#include "experiments/cli/option_flags.h"

#include <cstdio>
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

namespace {

// A CLI11 check from one of the core's value rules.
CLI::Validator value_rule(std::string (*problem)(const std::string&), const char* name) {
    return CLI::Validator([problem](std::string& text) { return problem(text); }, "", name);
}

// Integers are also rewritten in canonical form: CLI11 converts in base 0, which would read the
// plain decimal "010" as octal 8.
CLI::Validator canonical_integer() {
    return CLI::Validator(
        [](std::string& text) {
            const std::string problem = integer_problem(text);
            if (problem.empty()) text = std::to_string(integer_value(text));
            return problem;
        },
        "", "integer");
}

}  // namespace

void require_value_rules(CLI::App& app) {
    static const CLI::Validator integer = canonical_integer();
    static const CLI::Validator number = value_rule(number_problem, "number");
    static const CLI::Validator boolean = value_rule(boolean_problem, "boolean");
    for (CLI::Option* opt : app.get_options()) {
        if (opt->get_type_size_max() == 0) continue;  // a flag without a value (--dry-run)
        const std::string type = opt->get_type_name();
        auto is = [&](const std::string& name) {
            return type == name || type.rfind(name + ":", 0) == 0;
        };
        if (is("INT")) opt->transform(integer);
        if (is("FLOAT")) opt->check(number);
        if (is("BOOLEAN")) opt->check(boolean);
    }
    for (CLI::App* sub : app.get_subcommands({})) require_value_rules(*sub);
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
