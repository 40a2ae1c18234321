// Files of a run folder, written so that nothing is ever half-written: every write goes to a
// temporary file in the same folder and is renamed over the target.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace acerac {

// A file written atomically: bytes go to a temporary file in the same folder (`tmp`, by default
// PATH.tmp<pid>), which commit() fsyncs and renames over PATH (then fsyncs the folder). Any
// failure (ENOSPC, EFBIG, EIO, ...) throws RunFailure "cannot write PATH: <strerror>" and removes
// the temporary file, so PATH keeps its previous contents. Without commit() the destructor
// removes the temporary file.
class AtomicFile {
  public:
    explicit AtomicFile(std::string path, std::string tmp = "");
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;
    void write(const void* data, size_t size);
    void commit();

  private:
    [[noreturn]] void fail(int err);
    std::string path_, tmp_;
    int fd_ = -1;
};

// Writes text to path atomically (AtomicFile). Throws RunFailure.
void write_file_atomic(const std::string& path, const std::string& text);
std::string read_file(const std::string& path);

// A CSV table kept in memory and rewritten atomically on every flush (never appended to, so a
// failed or killed write cannot leave a torn last row).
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
    // The last row's numbers (empty when there are no rows).
    std::vector<double> last_row() const;

  private:
    std::string path_;
    std::vector<std::string> columns_;
    std::vector<std::string> rows_;
};

}  // namespace acerac
