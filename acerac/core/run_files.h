// Files of a run folder, written so that nothing is ever half-written: every write goes to a
// temporary file in the same folder and is renamed over the target.
#pragma once

#include <string>
#include <vector>

namespace acerac {

// Writes text to path atomically (temp file + fsync + rename). Throws std::runtime_error.
void write_file_atomic(const std::string& path, const std::string& text);
std::string read_file(const std::string& path);

// A CSV table kept in memory and rewritten atomically on every flush.
class CsvTable {
  public:
    CsvTable(std::string path, std::vector<std::string> columns);
    const std::vector<std::string>& columns() const { return columns_; }
    void add_row(const std::vector<double>& values);
    // Appends columns; rows already added get "nan" there (metrics that appear later, e.g. once
    // learning starts).
    void add_columns(const std::vector<std::string>& names);
    size_t rows() const { return rows_.size(); }
    void flush() const;
    // Rows already on disk (for resuming); checks the header matches, or adopts the file's
    // header when any_header is set.
    void load_existing(bool any_header = false);
    // Drops rows whose first column is > last (rows written after a checkpoint).
    void keep_rows_until(double last);

  private:
    std::string path_;
    std::vector<std::string> columns_;
    std::vector<std::string> rows_;
};

}  // namespace acerac
