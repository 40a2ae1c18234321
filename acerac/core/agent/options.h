// Options structs: one per algorithm, every option declared once, on one line of
//   ACERAC_OPTION(type, name, default, "help", time meaning, valid values [, "old_name", ...]);
// between ACERAC_OPTIONS_BEGIN and ACERAC_OPTIONS_END (docs/extending.md#options). The line gives
// the member with LibTorch's TORCH_ARG accessors (`gamma()`, fluent `gamma(0.98)`), and the
// field that for_each_field(f) visits: the single source of the --kebab-case flag, the config
// key, the help text, the --time-scale rescaling (docs/glossary.md#time-meanings) and the
// validation. Old names keep working in config files and flags, with a one-line deprecation
// warning. Rules between fields go into an optional `void check() const`.
#pragma once

#include <torch/arg.h>

#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace acerac {

// What an option means in time, so that `--time-scale K` (control step divided by K) can keep its
// real-time meaning: a count of env steps (×K), a per-step discount (γ → γ^(1/K)), a trace decay
// (λ → 1 − (1 − λ)/K), a per-step noise correlation (α → α^(1/K)), or nothing time-dependent.
enum class TimeMeaning { kNone, kStepCount, kDiscount, kTraceDecay, kNoiseCorrelation };

const char* to_string(TimeMeaning meaning);

// The values an option accepts. A value outside them is refused by validate() with one line that
// names the flag, the rule and the value: "--gamma must be in [0, 1] (got 1.5)". Every bound is
// written as an !(ok) test, so NaN breaks every rule but any().
class Rule {
  public:
    static Rule any();
    static Rule finite();
    static Rule positive();             // > 0
    static Rule positive_finite();      // > 0 and finite
    static Rule non_negative();         // >= 0
    static Rule non_negative_finite();  // >= 0 and finite
    static Rule unit();                 // [0, 1]
    static Rule below_one();            // [0, 1)
    static Rule rate();                 // (0, 1]
    static Rule at_least(int64_t min);
    static Rule between(int64_t min, int64_t max);
    static Rule one_of(std::vector<std::string> choices);
    static Rule layer_sizes();  // one layer at least, each of size >= 1

    // Throw std::invalid_argument when the value breaks the rule.
    void check(const std::string& name, double value) const;
    void check(const std::string& name, int64_t value) const;
    void check(const std::string&, bool) const {}
    void check(const std::string& name, const std::string& value) const;
    void check(const std::string& name, const std::vector<int64_t>& value) const;

    // The rule in words, for help texts: "in [0, 1]", "> 0 and finite", "relu or tanh"; "" for
    // any().
    std::string describe() const;

  private:
    static Rule interval(std::optional<double> lo, bool lo_open, std::optional<double> hi,
                         bool hi_open, bool finite);
    std::string broken(double value) const;  // "" if the value is in the bounds
    std::optional<double> lo_, hi_;
    bool lo_open_ = false, hi_open_ = false, finite_ = false, integer_ = false;
    std::vector<std::string> choices_;
    bool non_empty_ = false;
};

// Everything an options field declares besides its value.
struct FieldInfo {
    std::string name;  // snake_case; the flag is --kebab-case
    std::string help;
    TimeMeaning time = TimeMeaning::kNone;
    Rule rule = Rule::any();
    std::vector<std::string> old_names;  // deprecated spellings, still accepted
};

// Receives the fields of an options struct. One overload per supported field type.
class OptionVisitor {
  public:
    virtual ~OptionVisitor() = default;
    virtual void field(const FieldInfo& info, double& value) = 0;
    virtual void field(const FieldInfo& info, int64_t& value) = 0;
    virtual void field(const FieldInfo& info, bool& value) = 0;
    virtual void field(const FieldInfo& info, std::string& value) = 0;
    virtual void field(const FieldInfo& info, std::vector<int64_t>& value) = 0;
};

namespace detail {

template <int N>
struct FieldSlot {};

// Does Self declare a field in slot N? (Slots are numbered by __COUNTER__; other uses of it may
// leave gaps between them.)
template <typename Self, typename F, int N, typename = void>
struct HasSlot : std::false_type {};
template <typename Self, typename F, int N>
struct HasSlot<
    Self, F, N,
    std::void_t<decltype(std::declval<Self&>().acerac_field(std::declval<F&>(), FieldSlot<N>{}))>>
    : std::true_type {};

template <int N, typename Self, typename F>
void visit_slot(Self& self, F& f) {
    if constexpr (HasSlot<Self, F, N>::value) self.acerac_field(f, FieldSlot<N>{});
}

template <int First, typename Self, typename F, int... I>
void visit_slots(Self& self, F& f, std::integer_sequence<int, I...>) {
    (visit_slot<First + I>(self, f), ...);
}

std::vector<std::string> names(std::initializer_list<const char*> old_names);  // skips nullptr

template <typename T, typename = void>
struct HasCheck : std::false_type {};
template <typename T>
struct HasCheck<T, std::void_t<decltype(std::declval<const T&>().check())>> : std::true_type {};

template <typename Options>
void run_check(const Options& options) {
    if constexpr (HasCheck<Options>::value) options.check();
}

// Checks every field's rule, and each group's cross-field check() after its fields.
struct RuleChecker {
    template <typename T>
    void operator()(const FieldInfo& info, T& value) const {
        info.rule.check(info.name, value);
    }
};

template <typename F, typename Group>
void visit_group(F& f, Group& group) {
    group.for_each_field(f);
    if constexpr (std::is_same_v<F, RuleChecker>) run_check(group);
}

}  // namespace detail

// Every field's rule, then the struct's check() if it has one.
template <typename Options>
void validate_options(const Options& options) {
    detail::RuleChecker checker;
    const_cast<Options&>(options).for_each_field(checker);  // the checker only reads
    detail::run_check(options);
}

namespace detail {

// Forwards fields to an OptionVisitor. Also takes the field calls of options structs written by
// hand before 0.2, f(name, value, help, time [, {old names}]).
struct VisitorAdapter {
    OptionVisitor& visitor;
    template <typename T>
    void operator()(const FieldInfo& info, T& value) {
        visitor.field(info, value);
    }
    template <typename T>
    void operator()(const char* name, T& value, const char* help, TimeMeaning time,
                    std::initializer_list<const char*> old_names = {}) {
        visitor.field(FieldInfo{name, help, time, Rule::any(), names(old_names)}, value);
    }
};

}  // namespace detail

// Adapts an options struct's for_each_field to an OptionVisitor.
template <typename Options>
void visit_options(Options& options, OptionVisitor& visitor) {
    detail::VisitorAdapter adapter{visitor};
    options.for_each_field(adapter);
}

}  // namespace acerac

// Opens an options struct's declarations (first line of the struct).
#define ACERAC_OPTIONS_BEGIN \
  public:                    \
    static constexpr int acerac_first_slot_ = __COUNTER__

// One option: the member name_ with TORCH_ARG's accessors, and its field. `time` is a
// TimeMeaning enumerator (kNone, kStepCount, ...); `rule` a Rule (Rule::unit(), ...); the optional
// trailing arguments are old names. A default with a comma goes in parentheses:
// `(std::vector<int64_t>{256, 256})`.
#define ACERAC_OPTION(type, name, default_value, help, time, rule, ...) \
    ACERAC_OPTION_IF(true, type, name, default_value, help, time, rule, __VA_ARGS__)

// An option offered only when `offered` (an expression over the members) holds: otherwise it
// keeps its value and has no flag, key or rule.
#define ACERAC_OPTION_IF(offered, type, name, default_value, help, time, rule, ...) \
    TORCH_ARG(type, name) = default_value;                                          \
                                                                                    \
  public:                                                                           \
    template <typename AceracF>                                                     \
    void acerac_field(AceracF& f, ::acerac::detail::FieldSlot<__COUNTER__>) {       \
        if (offered) {                                                              \
            f(::acerac::FieldInfo{#name, help, ::acerac::TimeMeaning::time, rule,   \
                                  ::acerac::detail::names({__VA_ARGS__})},          \
              name##_);                                                             \
        }                                                                           \
    }                                                                               \
    static_assert(true, "")

// A group of options of another options struct (OffPolicyOptions, NoiseOptions): its fields are
// this struct's, its check() runs after them.
#define ACERAC_OPTION_GROUP(type, name, default_value)                        \
    TORCH_ARG(type, name) = default_value;                                    \
                                                                              \
  public:                                                                     \
    template <typename AceracF>                                               \
    void acerac_field(AceracF& f, ::acerac::detail::FieldSlot<__COUNTER__>) { \
        ::acerac::detail::visit_group(f, name##_);                            \
    }                                                                         \
    static_assert(true, "")

// Closes the declarations: for_each_field(f) visits the fields in declaration order; validate()
// checks every rule and check(), throwing std::invalid_argument for the first broken one.
#define ACERAC_OPTIONS_END                                                                      \
  public:                                                                                       \
    template <typename AceracF>                                                                 \
    void for_each_field(AceracF&& f) {                                                          \
        ::acerac::detail::visit_slots<acerac_first_slot_ + 1>(                                  \
            *this, f, std::make_integer_sequence<int, __COUNTER__ - acerac_first_slot_ - 1>{}); \
    }                                                                                           \
    void validate() const { ::acerac::validate_options(*this); }                                \
    static_assert(true, "")
