#include "acerac/core/base/config_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "acerac/core/base/strings.h"

namespace acerac {

namespace {

[[noreturn]] void malformed(const std::string& path, int line, const std::string& why,
                            const std::string& text) {
    throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + why + ": '" + text +
                                "'");
}

bool valid_key(const std::string& key) {
    if (key.empty()) return false;
    for (char c : key) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '-' || c == '_';
        if (!ok) return false;
    }
    return true;
}

// A scalar: a quoted string (quotes removed) or a bare word without spaces, quotes or brackets.
bool parse_scalar(const std::string& raw, std::string& out) {
    const std::string v = trim(raw);
    if (v.size() >= 2 && (v.front() == '"' || v.front() == '\'') && v.back() == v.front()) {
        out = v.substr(1, v.size() - 2);
        return out.find(v.front()) == std::string::npos;
    }
    if (v.empty()) return false;
    for (char c : v)
        if (c == ' ' || c == '\t' || c == '"' || c == '\'' || c == '[' || c == ']' || c == '=')
            return false;
    out = v;
    return true;
}

// Strips a trailing `# comment` that is not inside quotes.
std::string strip_comment(const std::string& line) {
    char quote = 0;
    for (size_t i = 0; i < line.size(); ++i) {
        const char c = line[i];
        if (quote) {
            if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
            quote = c;
        } else if (c == '#') {
            return line.substr(0, i);
        }
    }
    return line;
}

}  // namespace

std::string ConfigFile::value(const std::string& key) const {
    const ConfigEntry* e = find(key);
    return e && !e->values.empty() ? e->values.front() : "";
}

const ConfigEntry* ConfigFile::find(const std::string& key) const {
    for (const auto& e : entries)
        if (e.key == key) return &e;
    return nullptr;
}

ConfigFile parse_config(const std::string& text, const std::string& path) {
    ConfigFile file;
    file.path = path;
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) {
        ++number;
        if (!raw.empty() && raw.back() == '\r') raw.pop_back();
        const std::string line = trim(strip_comment(raw));
        if (line.empty()) continue;
        if (line.front() == '[') {
            if (line != "[train]") {
                throw std::invalid_argument(path + ":" + std::to_string(number) +
                                            ": unknown section " + line);
            }
            continue;
        }
        const size_t eq = line.find('=');
        if (eq == std::string::npos) malformed(path, number, "expected key = value", raw);
        ConfigEntry entry;
        entry.key = trim(line.substr(0, eq));
        entry.line = number;
        if (!valid_key(entry.key)) malformed(path, number, "bad key", raw);
        if (file.find(entry.key)) malformed(path, number, "key given twice", raw);
        const std::string value = trim(line.substr(eq + 1));
        if (!value.empty() && value.front() == '[') {
            if (value.back() != ']') malformed(path, number, "unterminated list", raw);
            const std::string inner = trim(value.substr(1, value.size() - 2));
            if (!inner.empty()) {
                for (const std::string& part : split(inner, ',')) {
                    std::string element;
                    if (!parse_scalar(part, element)) malformed(path, number, "bad list", raw);
                    entry.values.push_back(element);
                }
            }
        } else {
            std::string scalar;
            if (!parse_scalar(value, scalar)) malformed(path, number, "bad value", raw);
            entry.values.push_back(scalar);
        }
        file.entries.push_back(std::move(entry));
    }
    return file;
}

ConfigFile read_config_file(const std::string& path) {
    // A directory opens as an empty stream, a FIFO blocks: neither is a config.
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) {
        throw std::runtime_error("cannot read config file '" + path + "': not a regular file");
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read config file '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return parse_config(text.str(), path);
}

}  // namespace acerac
