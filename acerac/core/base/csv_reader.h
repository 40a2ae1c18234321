// The one reader of CSV files (resumed results.csv / progress.csv, `acerac replay --actions`):
// a header line, then rows of exactly as many comma-separated cells; blank lines are skipped.
// A malformed line is rejected with the file, its line number and the reason.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace acerac {

enum class CsvNumber {
    kFinite,  // a finite number
    kAny,     // a number, nan or ±inf (metrics not defined yet are written as nan)
};

struct CsvData {
    std::string path;
    std::vector<std::string> header;             // trimmed column names
    std::vector<std::vector<std::string>> rows;  // trimmed cells, header.size() per row
    std::vector<int> lines;                      // 1-based line number of each row
    std::vector<std::string> texts;              // each row's line as written (trimmed)

    // Index of a column, or -1.
    int column(const std::string& name) const;
    // The cell as a number; throws std::invalid_argument "FILE:LINE: column 'c': ...".
    double number(size_t row, size_t col, CsvNumber rule = CsvNumber::kFinite) const;
    // Every cell of every row a number under rule (checked in file order).
    void require_numbers(CsvNumber rule) const;
    // "FILE:LINE" of a row, for messages.
    std::string where(size_t row) const;
};

// Throws std::invalid_argument ("FILE:LINE: reason") for a malformed file (no header, duplicate
// or empty column names, a row with the wrong number of cells) and std::runtime_error when the
// file cannot be read.
CsvData read_csv(const std::string& path);
CsvData parse_csv(const std::string& text, const std::string& path);

}  // namespace acerac
