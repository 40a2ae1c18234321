// Config files are applied in the core (acerac/core/run/run_config.h) and flags by CLI11: the same
// text must give the same value (or the same refusal) both ways, for every field type. The CLI11
// side is the real flag binding (CliBinder, require_value_rules), parsed as `acerac` parses argv.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "acerac/core/base/strings.h"
#include "acerac/core/run/run_config.h"
#include "experiments/cli/option_flags.h"

namespace {

// One field of each type.
struct Fields {
    double number = 0.25;
    int64_t integer = 7;
    bool boolean = false;
    std::string text = "x";
    std::vector<int64_t> sizes{3};
    void visit(acerac::OptionVisitor& v) {
        v.field(info("number"), number);
        v.field(info("integer"), integer);
        v.field(info("boolean"), boolean);
        v.field(info("text"), text);
        v.field(info("sizes", {"old_sizes"}), sizes);
    }
    static acerac::FieldInfo info(const std::string& name, std::vector<std::string> old = {}) {
        return acerac::FieldInfo{name, "the " + name, acerac::TimeMeaning::kNone,
                                 acerac::Rule::any(), std::move(old)};
    }
};

struct Outcome {
    bool ok = false;
    Fields fields;
};

// `--key=text` through CLI11, as the program binds and checks its flags.
Outcome from_flag(const std::string& key, const std::string& text) {
    Outcome out;
    CLI::App app;
    acerac::cli::CliBinder binder(&app, "fields");
    out.fields.visit(binder);
    acerac::cli::require_value_rules(app);
    try {
        // "--key=" reads as a flag without its value; an empty value is a separate argument.
        app.parse(text.empty() ? std::vector<std::string>{"", "--" + key}
                               : std::vector<std::string>{"--" + key + "=" + text});
        out.ok = true;
    } catch (const CLI::ParseError&) {
    }
    return out;
}

// `key = text` in a config file, through the core.
Outcome from_file(const std::string& key, const std::vector<std::string>& values) {
    Outcome out;
    acerac::ConfigFile file;
    file.path = "test.ini";
    file.entries.push_back(acerac::ConfigEntry{key, values, 1});
    try {
        acerac::apply_config_files({file}, [&](acerac::OptionVisitor& v) { out.fields.visit(v); },
                                   {});
        out.ok = true;
    } catch (const std::invalid_argument&) {
    }
    return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void check_same(const std::string& key, const std::string& text) {
    INFO(key << " = '" << text << "'");
    const Outcome flag = from_flag(key, text), file = from_file(key, {text});
    REQUIRE(flag.ok == file.ok);
    if (!flag.ok) return;
    CHECK(same_bits(flag.fields.number, file.fields.number));
    CHECK(flag.fields.integer == file.fields.integer);
    CHECK(flag.fields.boolean == file.fields.boolean);
    CHECK(flag.fields.text == file.fields.text);
    CHECK(flag.fields.sizes == file.fields.sizes);
}

}  // namespace

TEST_CASE("a config file's value reads as the same text does as a flag", "[configs]") {
    const std::vector<std::string> numbers{"0",      "-0",
                                           "1",      "-1.5",
                                           "1e-3",   "1E+300",
                                           "1e400",  "-1e400",
                                           "1e-320", "inf",
                                           "-inf",   "nan",
                                           "NaN",    "0x1p3",
                                           "1.",     ".5",
                                           "abc",    "",
                                           "1.5x",   "0.1",
                                           "1e",     "--1",
                                           "+2.5",   "3.14159265358979323846264338327950288",
                                           "1,5",    "0.30000000000000004"};
    for (const auto& t : numbers) check_same("number", t);
    // Shortest round-trip texts of random doubles, as config.ini holds them, and 17 digits.
    std::mt19937_64 gen(11);
    std::uniform_real_distribution<double> exponent(-30, 30), mantissa(-1, 1);
    for (int i = 0; i < 500; ++i) {
        const double x = mantissa(gen) * std::pow(10.0, exponent(gen));
        char digits[64];
        std::snprintf(digits, sizeof digits, "%.17g", x);
        check_same("number", digits);
        check_same("number", acerac::format_double(x));
    }
    for (const auto& t :
         {"0", "-0", "+5", "010", "9223372036854775807", "9223372036854775808",
          "-9223372036854775808", "-9223372036854775809", "1e5", "1.0", "0x10", " 5", "abc", ""})
        check_same("integer", t);
    for (const auto& t : {"true",
                          "false",
                          "TRUE",
                          "True",
                          "on",
                          "off",
                          "yes",
                          "no",
                          "enable",
                          "disable",
                          "1",
                          "0",
                          "2",
                          "-1",
                          "t",
                          "f",
                          "y",
                          "n",
                          "+",
                          "-",
                          "x",
                          "12abc",
                          "00",
                          "+0",
                          "-0",
                          "+7",
                          "maybe",
                          "",
                          "Yes",
                          "OFF",
                          "99999999999999999999999",
                          "-99999999999999999999999"})
        check_same("boolean", t);
    for (const auto& t : {"a b", "", "42", "x,y"}) check_same("text", t);
    for (const auto& t :
         {"256,256", "64", "1,,2", "1,", ",1", ",", "a,1", "010", "-3,+4", "9223372036854775808,1"})
        check_same("sizes", t);
}

TEST_CASE("config files: first file wins, flags win over files, old keys warn", "[configs]") {
    auto file = [](const std::string& path, const std::string& text) {
        return acerac::parse_config(text, path);
    };
    Fields fields;
    const auto applied =
        acerac::apply_config_files({file("a.ini", "number = 1.5\nold_sizes = [4, 5]\n"),
                                    file("b.ini", "number = 2.5\ninteger = 9\ntext = \"b\"\n")},
                                   [&](acerac::OptionVisitor& v) { fields.visit(v); }, {"text"});
    CHECK(fields.number == 1.5);  // a.ini first
    CHECK(fields.integer == 9);   // only b.ini has it
    CHECK(fields.text == "x");    // given as a flag: kept
    CHECK(fields.sizes == std::vector<int64_t>{4, 5});
    CHECK(applied.sources.at("number") == "a.ini");
    CHECK(applied.sources.at("integer") == "b.ini");
    CHECK(applied.sources.count("text") == 0);
    REQUIRE(applied.warnings.size() == 1);
    CHECK(applied.warnings[0] == "a.ini:2: key 'old_sizes' is deprecated, use 'sizes'");

    using Catch::Contains;
    auto apply = [&](const std::string& text) {
        Fields f;
        acerac::apply_config_files({file("c.ini", text)},
                                   [&](acerac::OptionVisitor& v) { f.visit(v); }, {});
    };
    CHECK_THROWS_WITH(apply("number = 1\nnosuch = 2\n"), "c.ini:2: unknown key 'nosuch'");
    CHECK_THROWS_WITH(apply("integer = abc\n"),
                      "c.ini:1: key 'integer': bad value 'abc' ('abc' is not an integer)");
    CHECK_THROWS_WITH(apply("integer = [1, 2]\n"), Contains("one value expected"));
    CHECK_THROWS_WITH(apply("sizes = []\n"), Contains("an empty list"));
    CHECK_NOTHROW(apply("algo = sac\nenv = Hopper\n"));  // read by the run setup itself
}
