#include "acerac/core/strings.h"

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
