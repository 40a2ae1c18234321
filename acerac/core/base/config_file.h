// The one reader of config files (per-env defaults, --config files, a run's config.ini): lines
// `key = value` in the TOML subset the run folders are written in — numbers, true/false, quoted
// strings, [a, b] lists — with `#` comments, blank lines and an optional [train] section header.
// Anything else is rejected with the file, the line number and the line.
#pragma once

#include <string>
#include <vector>

namespace acerac {

struct ConfigEntry {
    std::string key;                  // as written (kebab-case or snake_case)
    std::vector<std::string> values;  // one value, or the elements of a [list]
    int line = 0;                     // 1-based line number in the file
};

struct ConfigFile {
    std::string path;
    std::vector<ConfigEntry> entries;  // in file order
    // The value of `key` ("" when absent; the first element of a list).
    std::string value(const std::string& key) const;
    const ConfigEntry* find(const std::string& key) const;
};

// Throws std::invalid_argument ("FILE:LINE: ...") for malformed lines and duplicate keys, and
// std::runtime_error when the file cannot be read.
ConfigFile read_config_file(const std::string& path);
ConfigFile parse_config(const std::string& text, const std::string& path);

}  // namespace acerac
