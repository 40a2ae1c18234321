#include "acerac/core/base/strings.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace acerac {

std::string join(const std::vector<std::string>& parts, const std::string& sep) {
    std::string out;
    for (size_t i = 0; i < parts.size(); ++i) {
        if (i) out += sep;
        out += parts[i];
    }
    return out;
}

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : text) {
        if (c == sep) {
            out.push_back(cur);
            cur.clear();
        } else {
            cur += c;
        }
    }
    out.push_back(cur);
    return out;
}

std::string trim(const std::string& text) {
    const char* ws = " \t\r\n";
    auto b = text.find_first_not_of(ws);
    if (b == std::string::npos) return "";
    auto e = text.find_last_not_of(ws);
    return text.substr(b, e - b + 1);
}

std::string kebab(const std::string& snake) {
    std::string out = snake;
    for (char& c : out)
        if (c == '_') c = '-';
    return out;
}

double parse_double(const std::string& text, const std::string& what) {
    std::string t = trim(text);
    if (t.empty()) throw std::invalid_argument(what + ": empty value");
    errno = 0;
    char* end = nullptr;
    double v = std::strtod(t.c_str(), &end);
    if (end != t.c_str() + t.size() || errno == ERANGE) {
        throw std::invalid_argument(what + ": '" + text + "' is not a number");
    }
    return v;
}

long long parse_int(const std::string& text, const std::string& what) {
    std::string t = trim(text);
    if (t.empty()) throw std::invalid_argument(what + ": empty value");
    errno = 0;
    char* end = nullptr;
    long long v = std::strtoll(t.c_str(), &end, 10);
    if (end != t.c_str() + t.size() || errno == ERANGE) {
        throw std::invalid_argument(what + ": '" + text + "' is not an integer");
    }
    return v;
}

namespace {

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// Levenshtein distance, two rows.
size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            cur[j] = std::min(
                {prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

}  // namespace

std::string case_insensitive_match(const std::string& given,
                                   const std::vector<std::string>& choices) {
    std::string found;
    for (const auto& c : choices) {
        if (lower(c) != lower(given)) continue;
        if (!found.empty()) return "";
        found = c;
    }
    return found;
}

std::string closest_choice(const std::string& given, const std::vector<std::string>& choices) {
    std::string best;
    size_t best_distance = 0;
    for (const auto& c : choices) {
        const size_t d = edit_distance(lower(given), lower(c));
        if (best.empty() || d < best_distance) best = c, best_distance = d;
    }
    const bool close = best_distance <= 2 && 2 * best_distance < std::max<size_t>(given.size(), 2);
    return close ? best : "";
}

std::string did_you_mean(const std::string& given, const std::vector<std::string>& choices) {
    const std::string c = closest_choice(given, choices);
    return c.empty() ? "" : " (did you mean " + c + "?)";
}

std::string format_double(double value) {
    if (std::isnan(value)) return "nan";
    if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
    char buf[64];
    for (int precision = 6; precision <= 17; ++precision) {
        std::snprintf(buf, sizeof buf, "%.*g", precision, value);
        if (std::strtod(buf, nullptr) == value) break;
    }
    return buf;
}

}  // namespace acerac
