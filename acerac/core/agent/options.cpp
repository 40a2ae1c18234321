#include "acerac/core/agent/options.h"

#include <cmath>

#include "acerac/core/agent/option_checks.h"
#include "acerac/core/base/strings.h"

namespace acerac {

const char* to_string(TimeMeaning meaning) {
    switch (meaning) {
        case TimeMeaning::kNone:
            return "none";
        case TimeMeaning::kStepCount:
            return "step count";
        case TimeMeaning::kDiscount:
            return "discount";
        case TimeMeaning::kTraceDecay:
            return "trace decay";
        case TimeMeaning::kNoiseCorrelation:
            return "noise correlation";
    }
    return "?";
}

namespace {

std::string number(double v, bool integer) {
    return integer ? std::to_string(static_cast<int64_t>(v)) : format_double(v);
}

// "a, b or c"
std::string alternatives(const std::vector<std::string>& choices) {
    std::string text;
    for (size_t i = 0; i < choices.size(); ++i) {
        if (i > 0) text += i + 1 == choices.size() ? " or " : ", ";
        text += choices[i];
    }
    return text;
}

}  // namespace

Rule Rule::interval(std::optional<double> lo, bool lo_open, std::optional<double> hi, bool hi_open,
                    bool finite) {
    Rule r;
    r.lo_ = lo;
    r.lo_open_ = lo_open;
    r.hi_ = hi;
    r.hi_open_ = hi_open;
    r.finite_ = finite;
    return r;
}

Rule Rule::any() { return Rule(); }
Rule Rule::finite() { return interval({}, false, {}, false, true); }
Rule Rule::positive() { return interval(0.0, true, {}, false, false); }
Rule Rule::positive_finite() { return interval(0.0, true, {}, false, true); }
Rule Rule::non_negative() { return interval(0.0, false, {}, false, false); }
Rule Rule::non_negative_finite() { return interval(0.0, false, {}, false, true); }
Rule Rule::unit() { return interval(0.0, false, 1.0, false, false); }
Rule Rule::below_one() { return interval(0.0, false, 1.0, true, false); }
Rule Rule::rate() { return interval(0.0, true, 1.0, false, false); }
Rule Rule::at_least(int64_t min) {
    Rule r = interval(static_cast<double>(min), false, {}, false, false);
    r.integer_ = true;
    return r;
}
Rule Rule::between(int64_t min, int64_t max) {
    Rule r = interval(static_cast<double>(min), false, static_cast<double>(max), false, false);
    r.integer_ = true;
    return r;
}
Rule Rule::one_of(std::vector<std::string> choices) {
    Rule r;
    r.choices_ = std::move(choices);
    return r;
}
Rule Rule::layer_sizes() {
    Rule r = at_least(1);
    r.non_empty_ = true;
    return r;
}

std::string Rule::describe() const {
    if (!choices_.empty()) return alternatives(choices_);
    std::string text;
    if (lo_ && hi_) {
        text = std::string("in ") + (lo_open_ ? "(" : "[") + number(*lo_, integer_) + ", " +
               number(*hi_, integer_) + (hi_open_ ? ")" : "]");
    } else if (lo_) {
        text = std::string(lo_open_ ? "> " : ">= ") + number(*lo_, integer_);
        if (finite_) text += " and finite";
    } else if (hi_) {
        text = std::string(hi_open_ ? "< " : "<= ") + number(*hi_, integer_);
    } else if (finite_) {
        text = "finite";
    }
    if (non_empty_) text = "one or more sizes " + text;
    return text;
}

std::string Rule::broken(double v) const {
    const bool ok = (!lo_ || (lo_open_ ? v > *lo_ : v >= *lo_)) &&
                    (!hi_ || (hi_open_ ? v < *hi_ : v <= *hi_)) && (!finite_ || std::isfinite(v));
    return ok ? "" : "must be " + describe();
}

void Rule::check(const std::string& name, double value) const {
    const std::string rule = broken(value);
    if (!rule.empty()) option_checks::bad_flag(name.c_str(), format_double(value), rule);
}

void Rule::check(const std::string& name, int64_t value) const {
    // Integers compare exactly: bounds are small, values may be near the int64 limits.
    const bool low = lo_ && value < static_cast<int64_t>(*lo_);
    const bool high = hi_ && value > static_cast<int64_t>(*hi_);
    if (low || high) {
        option_checks::bad_flag(name.c_str(), std::to_string(value),
                                non_empty_ ? "sizes must be >= 1" : "must be " + describe());
    }
}

void Rule::check(const std::string& name, const std::string& value) const {
    if (choices_.empty()) return;
    for (const std::string& choice : choices_) {
        if (value == choice) return;
    }
    option_checks::bad_flag(name.c_str(), "'" + value + "'", "must be " + alternatives(choices_));
}

void Rule::check(const std::string& name, const std::vector<int64_t>& value) const {
    if (non_empty_ && value.empty()) {
        option_checks::bad_flag(name.c_str(), "empty", "needs at least one layer");
    }
    for (int64_t v : value) check(name, v);
}

namespace detail {

std::vector<std::string> names(std::initializer_list<const char*> old_names) {
    std::vector<std::string> out;
    for (const char* name : old_names) {
        if (name != nullptr) out.emplace_back(name);
    }
    return out;
}

}  // namespace detail

}  // namespace acerac
