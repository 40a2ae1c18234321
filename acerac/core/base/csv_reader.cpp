#include "acerac/core/base/csv_reader.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "acerac/core/base/strings.h"

namespace acerac {

namespace {

[[noreturn]] void malformed(const std::string& path, int line, const std::string& why) {
    throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + why);
}

// Cells shown in messages are cut, so a binary file still gives one short line.
std::string shown(const std::string& text) {
    std::string out;
    for (char c : text.substr(0, 40)) out += (c >= 32 && c < 127) ? c : '?';
    return text.size() > 40 ? out + "..." : out;
}

std::vector<std::string> cells_of(const std::string& line) {
    std::vector<std::string> cells = split(line, ',');
    for (auto& c : cells) c = trim(c);
    return cells;
}

}  // namespace

int CsvData::column(const std::string& name) const {
    for (size_t c = 0; c < header.size(); ++c)
        if (header[c] == name) return static_cast<int>(c);
    return -1;
}

std::string CsvData::where(size_t row) const { return path + ":" + std::to_string(lines.at(row)); }

double CsvData::number(size_t row, size_t col, CsvNumber rule) const {
    const std::string& cell = rows.at(row).at(col);
    auto bad = [&](const std::string& why) {
        throw std::invalid_argument(where(row) + ": column '" + shown(header.at(col)) +
                                    "': " + why);
    };
    if (cell.empty()) bad("empty cell");
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(cell.c_str(), &end);
    // ERANGE on underflow still gives the nearest double; only overflow is an error.
    if (end != cell.c_str() + cell.size() || (errno == ERANGE && std::isinf(v))) {
        bad("'" + shown(cell) + "' is not a number");
    }
    if (rule == CsvNumber::kFinite && !std::isfinite(v)) bad("'" + shown(cell) + "' is not finite");
    return v;
}

void CsvData::require_numbers(CsvNumber rule) const {
    for (size_t r = 0; r < rows.size(); ++r)
        for (size_t c = 0; c < header.size(); ++c) number(r, c, rule);
}

CsvData parse_csv(const std::string& text, const std::string& path) {
    CsvData data;
    data.path = path;
    if (text.find('\0') != std::string::npos) {
        // A NUL byte: a binary or zero-filled (torn) file; name the line it is on.
        const size_t at = text.find('\0');
        int line = 1;
        for (size_t i = 0; i < at; ++i) line += text[i] == '\n';
        malformed(path, line, "NUL byte (not a text file)");
    }
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    bool have_header = false;
    while (std::getline(in, raw)) {
        ++number;
        const std::string line = trim(raw);
        if (line.empty()) continue;
        std::vector<std::string> cells = cells_of(line);
        if (!have_header) {
            for (size_t c = 0; c < cells.size(); ++c) {
                if (cells[c].empty()) malformed(path, number, "empty column name in the header");
                for (size_t k = 0; k < c; ++k) {
                    if (cells[k] == cells[c]) {
                        malformed(path, number, "column '" + shown(cells[c]) + "' given twice");
                    }
                }
            }
            data.header = std::move(cells);
            have_header = true;
            continue;
        }
        if (cells.size() != data.header.size()) {
            malformed(path, number,
                      std::to_string(cells.size()) + " fields, the header has " +
                          std::to_string(data.header.size()) + ": '" + shown(line) + "'");
        }
        data.rows.push_back(std::move(cells));
        data.lines.push_back(number);
        data.texts.push_back(line);
    }
    if (!have_header) malformed(path, number == 0 ? 1 : number, "empty file (no header line)");
    return data;
}

CsvData read_csv(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read '" + path + "'");
    std::ostringstream text;
    text << in.rdbuf();
    return parse_csv(text.str(), path);
}

}  // namespace acerac
