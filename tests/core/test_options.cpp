// Options declared once (acerac/core/agent/options.h, docs/extending.md#options): the rules
// against values on and across their bounds, the declaration macros against a struct written for
// the test, and every registered algorithm's declared rules against values that break them.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "acerac/core/agent/agent.h"
#include "acerac/core/agent/off_policy.h"
#include "acerac/core/agent/option_checks.h"
#include "acerac/core/agent/options.h"
#include "acerac/core/base/strings.h"
#include "tests/support/field_collector.h"

using acerac::Rule;
using acerac::testing::FieldCollector;
using Catch::Matchers::Equals;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename T>
std::string refusal(const Rule& rule, const T& value) {
    try {
        rule.check("some_field", value);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

template <typename T>
bool accepts(const Rule& rule, const T& value) {
    return refusal(rule, value).empty();
}

// A struct declared as an algorithm would, with every kind of declaration.
struct DemoOptions {
    TORCH_ARG(bool, fixed_std) = false;  // not an option: decides whether `scale` is offered

    ACERAC_OPTIONS_BEGIN;
    ACERAC_OPTION(double, gamma, 0.9, "discount", kDiscount, Rule::unit());
    ACERAC_OPTION(int64_t, window_length, 3, "steps", kStepCount, Rule::at_least(1), "tau",
                  "window");
    ACERAC_OPTION_GROUP(acerac::OffPolicyOptions, off_policy,
                        acerac::OffPolicyOptions().batch_size(32));
    ACERAC_OPTION_IF(!fixed_std_, double, scale, 0.5, "exploration std", kNone,
                     Rule::positive_finite());
    ACERAC_OPTION(std::string, activation, "tanh", "hidden activation", kNone,
                  Rule::one_of({"relu", "tanh"}));
    ACERAC_OPTION(std::vector<int64_t>, hidden, (std::vector<int64_t>{8, 4}), "sizes", kNone,
                  Rule::layer_sizes());
    ACERAC_OPTIONS_END;

    void check() const {
        if (off_policy_.batch_size() > window_length_ * 100) {
            acerac::option_checks::bad_flag("batch_size", std::to_string(off_policy_.batch_size()),
                                            "must be <= 100 windows");
        }
    }
};

struct Field {
    acerac::FieldInfo info;
    std::string value;  // as text
};

// Collects what the fields declare, and their values.
struct Collector {
    std::vector<Field> fields;
    template <typename T>
    void operator()(const acerac::FieldInfo& info, T& value) {
        fields.push_back({info, text(value)});
    }
    static std::string text(double v) { return acerac::format_double(v); }
    static std::string text(int64_t v) { return std::to_string(v); }
    static std::string text(bool v) { return v ? "true" : "false"; }
    static std::string text(const std::string& v) { return v; }
    static std::string text(const std::vector<int64_t>& v) {
        std::string out;
        for (int64_t x : v) out += (out.empty() ? "" : ",") + std::to_string(x);
        return out;
    }
};

std::vector<std::string> names_of(const std::vector<Field>& fields) {
    std::vector<std::string> names;
    for (const Field& f : fields) names.push_back(f.info.name);
    return names;
}

// Doubles every floating-point option.
struct Doubler {
    void operator()(const acerac::FieldInfo&, double& v) { v *= 2; }
    template <typename T>
    void operator()(const acerac::FieldInfo&, T&) {}
};

std::string validation_error(const DemoOptions& options) {
    try {
        options.validate();
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("rules accept their bounds and refuse what lies beyond, NaN included", "[options]") {
    CHECK(accepts(Rule::unit(), 0.0));
    CHECK(accepts(Rule::unit(), 1.0));
    CHECK_THAT(refusal(Rule::unit(), 1.5), Equals("--some-field must be in [0, 1] (got 1.5)"));
    CHECK_FALSE(accepts(Rule::unit(), -1e-12));
    CHECK(accepts(Rule::below_one(), 0.0));
    CHECK_THAT(refusal(Rule::below_one(), 1.0), Equals("--some-field must be in [0, 1) (got 1)"));
    CHECK_FALSE(accepts(Rule::rate(), 0.0));
    CHECK(accepts(Rule::rate(), 1.0));
    CHECK(accepts(Rule::positive(), kInf));
    CHECK_THAT(refusal(Rule::positive(), 0.0), Equals("--some-field must be > 0 (got 0)"));
    CHECK_THAT(refusal(Rule::positive_finite(), kInf),
               Equals("--some-field must be > 0 and finite (got inf)"));
    CHECK(accepts(Rule::non_negative(), 0.0));
    CHECK_FALSE(accepts(Rule::non_negative(), -1e-300));
    CHECK_FALSE(accepts(Rule::non_negative_finite(), kInf));
    CHECK(accepts(Rule::finite(), -1e300));
    CHECK_THAT(refusal(Rule::finite(), -kInf), Equals("--some-field must be finite (got -inf)"));
    for (const Rule& rule :
         {Rule::unit(), Rule::below_one(), Rule::rate(), Rule::positive(), Rule::positive_finite(),
          Rule::non_negative(), Rule::non_negative_finite(), Rule::finite()}) {
        INFO(rule.describe());
        CHECK_FALSE(accepts(rule, kNaN));
    }
    CHECK(accepts(Rule::any(), kNaN));
    CHECK(Rule::any().describe().empty());
}

TEST_CASE("integer rules compare exactly at the int64 limits", "[options]") {
    CHECK(accepts(Rule::at_least(0), int64_t{0}));
    CHECK_THAT(refusal(Rule::at_least(1), int64_t{0}), Equals("--some-field must be >= 1 (got 0)"));
    CHECK_FALSE(accepts(Rule::at_least(0), std::numeric_limits<int64_t>::min()));
    CHECK(accepts(Rule::at_least(0), std::numeric_limits<int64_t>::max()));
    CHECK(accepts(Rule::between(1, 1000), int64_t{1000}));
    CHECK_THAT(refusal(Rule::between(1, 1000), int64_t{1001}),
               Equals("--some-field must be in [1, 1000] (got 1001)"));
    CHECK_FALSE(accepts(Rule::between(1, 1000), std::numeric_limits<int64_t>::max()));
}

TEST_CASE("choice and layer-size rules name what they accept", "[options]") {
    const Rule activation = Rule::one_of({"relu", "tanh"});
    CHECK(accepts(activation, std::string("tanh")));
    CHECK_THAT(refusal(activation, std::string("Tanh")),
               Equals("--some-field must be relu or tanh (got 'Tanh')"));
    CHECK_THAT(Rule::one_of({"a", "b", "c"}).describe(), Equals("a, b or c"));
    CHECK(accepts(Rule::any(), std::string("anything")));
    CHECK(accepts(Rule::layer_sizes(), std::vector<int64_t>{1}));
    CHECK_THAT(refusal(Rule::layer_sizes(), std::vector<int64_t>{}),
               Equals("--some-field needs at least one layer (got empty)"));
    CHECK_THAT(refusal(Rule::layer_sizes(), std::vector<int64_t>{64, 0}),
               Equals("--some-field sizes must be >= 1 (got 0)"));
}

TEST_CASE("one declaration gives the member, its default and its field, in order", "[options]") {
    DemoOptions options;
    CHECK(options.gamma() == 0.9);
    CHECK(options.off_policy().batch_size() == 32);
    CHECK(options.off_policy().buffer_size() == acerac::OffPolicyOptions().buffer_size());
    CHECK(options.hidden() == std::vector<int64_t>{8, 4});
    CHECK(DemoOptions().gamma(0.5).window_length(7).gamma() == 0.5);  // fluent, as TORCH_ARG

    Collector all;
    options.for_each_field(all);
    // A group's fields in place, its own nested group's (normalisation) included.
    CHECK(names_of(all.fields) ==
          std::vector<std::string>{"gamma", "window_length", "buffer_size", "batch_size",
                                   "learning_starts", "gradient_steps", "train_every",
                                   "normalize_obs", "normalize_reward", "normalize_clip", "scale",
                                   "activation", "hidden"});
    const Field& window = all.fields[1];
    CHECK(window.info.help == "steps");
    CHECK(window.info.time == acerac::TimeMeaning::kStepCount);
    CHECK(window.info.old_names == std::vector<std::string>{"tau", "window"});
    CHECK(window.info.rule.describe() == ">= 1");
    CHECK(all.fields[0].info.old_names.empty());
    CHECK(all.fields[3].value == "32");
    CHECK(all.fields[12].value == "8,4");

    // The visitor writes through to the members.
    Doubler doubler;
    options.for_each_field(doubler);
    CHECK(options.gamma() == 1.8);
    CHECK(options.scale() == 1.0);
}

TEST_CASE("an option offered on a condition has no field when the condition fails", "[options]") {
    DemoOptions options;
    options.fixed_std(true).scale(-1.0);  // not offered: neither visited nor checked
    Collector all;
    options.for_each_field(all);
    const std::vector<std::string> names = names_of(all.fields);
    CHECK(std::count(names.begin(), names.end(), "scale") == 0);
    CHECK(names.size() == 12);
    CHECK_NOTHROW(options.validate());
    options.fixed_std(false);
    CHECK_THAT(validation_error(options), Equals("--scale must be > 0 and finite (got -1)"));
}

TEST_CASE("validate checks every rule, a group's included, then check()", "[options]") {
    CHECK_NOTHROW(DemoOptions().validate());
    CHECK_THAT(validation_error(DemoOptions().gamma(kNaN)),
               Equals("--gamma must be in [0, 1] (got nan)"));
    CHECK_THAT(validation_error(DemoOptions().activation("gelu")),
               Equals("--activation must be relu or tanh (got 'gelu')"));
    DemoOptions bad_group;
    bad_group.off_policy().learning_starts(-1);
    CHECK_THAT(validation_error(bad_group), Equals("--learning-starts must be >= 0 (got -1)"));
    DemoOptions crossed;
    crossed.off_policy().batch_size(400);
    CHECK_THAT(validation_error(crossed), Equals("--batch-size must be <= 100 windows (got 400)"));
    // The field's own rule comes first: window_length 0 breaks it before check() divides by it.
    crossed.window_length(0);
    CHECK_THAT(validation_error(crossed), Equals("--window-length must be >= 1 (got 0)"));
}

namespace {

// An options struct as written before 0.2: its own for_each_field and validate().
struct HandWrittenOptions {
    TORCH_ARG(double, lr) = 1e-3;
    TORCH_ARG(acerac::OffPolicyOptions, off_policy) = acerac::OffPolicyOptions();

  public:
    template <typename F>
    void for_each_field(F&& f) {
        f("lr", lr_, "step-size", acerac::TimeMeaning::kNone, {"learning_rate"});
        off_policy_.for_each_field(f);
    }
};

}  // namespace

TEST_CASE("options structs written by hand before 0.2 still visit", "[options]") {
    HandWrittenOptions options;
    FieldCollector collector;
    acerac::visit_options(options, collector);
    REQUIRE(collector.fields.size() == 9);  // lr, then the off-policy group's eight
    CHECK(collector.fields[0].name == "lr");
    CHECK(collector.fields[0].old_names == std::vector<std::string>{"learning_rate"});
    CHECK(collector.fields[0].rule.describe().empty());
    CHECK(collector.fields[1].name == "buffer_size");
    CHECK(collector.fields[1].rule.describe() == ">= 1");
}

namespace {

// Sets one field, by name, to a value its rule refuses; `done` says whether it found one.
struct Breaker : acerac::OptionVisitor {
    std::string target;
    bool done = false;
    explicit Breaker(std::string name) : target(std::move(name)) {}
    template <typename T>
    void set(const acerac::FieldInfo& f, T& v, const T& bad) {
        if (f.name != target || f.rule.describe().empty()) return;
        v = bad;
        done = true;
    }
    void field(const acerac::FieldInfo& f, double& v) override { set(f, v, kNaN); }
    void field(const acerac::FieldInfo& f, int64_t& v) override {
        set(f, v, std::numeric_limits<int64_t>::min());
    }
    void field(const acerac::FieldInfo&, bool&) override {}
    void field(const acerac::FieldInfo& f, std::string& v) override {
        set(f, v, std::string("no-such-value"));
    }
    void field(const acerac::FieldInfo& f, std::vector<int64_t>& v) override {
        set(f, v, std::vector<int64_t>{});
    }
};

}  // namespace

TEST_CASE("every algorithm's defaults keep its rules and each declared rule is enforced",
          "[options][registry]") {
    for (const auto& algo : acerac::agent_registry().names()) {
        INFO(algo);
        auto factory = acerac::agent_registry().get(algo).make_factory();
        CHECK_NOTHROW(factory->validate());
        FieldCollector collector;
        factory->visit(collector);
        int ruled = 0;
        for (const auto& field : collector.fields) {
            INFO(field.name);
            auto broken = acerac::agent_registry().get(algo).make_factory();
            Breaker breaker(field.name);
            broken->visit(breaker);
            if (!breaker.done) continue;
            ++ruled;
            std::string error;
            try {
                broken->validate();
            } catch (const std::invalid_argument& e) {
                error = e.what();
            }
            // Named by its flag, or (a choice that another rule then reads) refused at all.
            CHECK_THAT(error, Catch::Matchers::StartsWith("--" + acerac::kebab(field.name) + " "));
        }
        if (algo != "random") CHECK(ruled >= 5);
    }
}
