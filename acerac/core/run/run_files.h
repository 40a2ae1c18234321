// Files of a run folder, written so that nothing is ever half-written: every write goes to a
// temporary file in the same folder and is renamed over the target.
#pragma once

#include <cstddef>
#include <cstdint>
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

// What a checkpoint records of a CSV table, so that a resume can prove the file still begins with
// exactly the lines the run wrote (docs/training.md#resume-checks).
struct CsvTableRecord {
    int64_t bytes = 0;               // the file's size at the checkpoint (0: not written yet)
    std::vector<int64_t> line_crcs;  // CRC-32 of each line then, the header first
};

// A CSV table whose rows are appended to its file: bytes written stay proportional to the bytes
// kept. A failed append is cut back, so the file is always a clean prefix of the table; the file
// is rewritten atomically only when it is new or its header changes.
class CsvTable {
  public:
    CsvTable(std::string path, std::vector<std::string> columns);
    const std::vector<std::string>& columns() const { return columns_; }
    void add_row(const std::vector<double>& values);
    // Appends columns; rows already added get "nan" there (metrics that appear later, e.g. once
    // learning starts). The next flush rewrites the file.
    void add_columns(const std::vector<std::string>& names);
    size_t rows() const { return rows_.size(); }
    // Writes the rows added since the last flush. Throws RunFailure "cannot write PATH: why".
    void flush();
    // Makes what flush wrote durable (fsync), e.g. before a checkpoint records it.
    void sync() const;
    // The file as written so far (every row flushed).
    CsvTableRecord record() const;
    // Resuming: the file must begin with exactly the recorded lines, and is cut to them. Throws
    // std::runtime_error "PATH:LINE: ..." for the first line that differs, or naming the size.
    void restore(const CsvTableRecord& record, const std::string& checkpoint);
    // Rows already on disk (for resuming); checks the header matches, or adopts the file's
    // header when any_header is set.
    void load_existing(bool any_header = false);
    // Drops rows whose first column is > last (rows written after a checkpoint).
    void keep_rows_until(double last);
    // The last row's numbers (empty when there are no rows).
    std::vector<double> last_row() const;

  private:
    void rewrite();
    void append(const std::string& text);

    std::string path_;
    std::vector<std::string> columns_;
    std::vector<std::string> rows_;
    size_t written_ = 0;         // rows in the file
    bool file_current_ = false;  // the file's header is columns_
    int64_t bytes_ = 0;          // the file's size
    std::vector<int64_t> line_crcs_;
};

}  // namespace acerac
