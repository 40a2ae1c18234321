#include "acerac/core/run/run_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "acerac/core/archive/tensor_archive.h"
#include "acerac/core/base/csv_reader.h"
#include "acerac/core/base/run_failure.h"
#include "acerac/core/base/strings.h"

namespace acerac {

AtomicFile::AtomicFile(std::string path, std::string tmp)
    : path_(std::move(path)),
      tmp_(tmp.empty() ? path_ + ".tmp" + std::to_string(::getpid()) : std::move(tmp)) {
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) fail(errno);
}

AtomicFile::~AtomicFile() {
    if (fd_ >= 0) {
        ::close(fd_);
        ::unlink(tmp_.c_str());
    }
}

void AtomicFile::fail(int err) {
    if (fd_ >= 0) {
        ::close(fd_);
        fd_ = -1;
    }
    ::unlink(tmp_.c_str());
    throw RunFailure("cannot write " + path_ + ": " + std::strerror(err));
}

namespace {

// Writes all `size` bytes to `fd`; 0, or the errno of the write that failed. With SIGXFSZ ignored
// (the CLI does), a write past the file size limit fails with EFBIG.
int write_all(int fd, const void* data, size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd, p, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return n < 0 ? errno : ENOSPC;
        p += n;
        size -= static_cast<size_t>(n);
    }
    return 0;
}

}  // namespace

void AtomicFile::write(const void* data, size_t size) {
    if (const int err = write_all(fd_, data, size)) fail(err);
}

void AtomicFile::commit() {
    // close() can report a delayed write error (NFS), fsync() one of the page cache.
    if (::fsync(fd_) != 0) fail(errno);
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) {
        const int err = errno;
        ::unlink(tmp_.c_str());
        throw RunFailure("cannot write " + path_ + ": " + std::strerror(err));
    }
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) {
        const int err = errno;
        ::unlink(tmp_.c_str());
        throw RunFailure("cannot write " + path_ + ": rename from " + tmp_ + ": " +
                         std::strerror(err));
    }
    // The rename itself is durable once the folder is synced (best effort: some filesystems
    // refuse fsync on a directory).
    const size_t slash = path_.rfind('/');
    const std::string dir = slash == std::string::npos ? "." : path_.substr(0, slash + 1);
    const int dir_fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir_fd >= 0) {
        ::fsync(dir_fd);
        ::close(dir_fd);
    }
}

void write_file_atomic(const std::string& path, const std::string& text) {
    AtomicFile file(path);
    file.write(text.data(), text.size());
    file.commit();
}

std::string read_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot read " + path);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

CsvTable::CsvTable(std::string path, std::vector<std::string> columns)
    : path_(std::move(path)), columns_(std::move(columns)) {}

void CsvTable::add_row(const std::vector<double>& values) {
    if (values.size() != columns_.size()) {
        throw std::logic_error(path_ + ": row has " + std::to_string(values.size()) +
                               " values for " + std::to_string(columns_.size()) + " columns");
    }
    std::vector<std::string> cells;
    for (double v : values) cells.push_back(format_double(v));
    rows_.push_back(join(cells, ","));
}

void CsvTable::add_columns(const std::vector<std::string>& names) {
    if (!names.empty()) file_current_ = false;  // the header changes: the next flush rewrites
    for (const auto& n : names) {
        columns_.push_back(n);
        for (auto& r : rows_) r += ",nan";
    }
}

namespace {

int64_t line_crc(const std::string& line) {
    return static_cast<int64_t>(crc32_of(line.data(), line.size()));
}

[[noreturn]] void write_failed(const std::string& path, int err) {
    throw RunFailure("cannot write " + path + ": " + std::strerror(err));
}

}  // namespace

void CsvTable::flush() {
    if (!file_current_) {
        rewrite();
        return;
    }
    std::string text;
    for (size_t i = written_; i < rows_.size(); ++i) text += rows_[i] + "\n";
    if (!text.empty()) append(text);
}

void CsvTable::rewrite() {
    std::string text = join(columns_, ",") + "\n";
    for (const auto& r : rows_) text += r + "\n";
    write_file_atomic(path_, text);
    line_crcs_ = {line_crc(join(columns_, ","))};
    for (const auto& r : rows_) line_crcs_.push_back(line_crc(r));
    bytes_ = static_cast<int64_t>(text.size());
    written_ = rows_.size();
    file_current_ = true;
}

void CsvTable::append(const std::string& text) {
    const int fd = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0) write_failed(path_, errno);
    if (const int err = write_all(fd, text.data(), text.size())) {
        // e.g. EFBIG past `ulimit -f`, ENOSPC: cut back to the last whole row.
        if (::ftruncate(fd, bytes_) != 0) {
            // The file keeps a torn tail; a resume cuts it to the checkpoint's size anyway.
        }
        ::close(fd);
        write_failed(path_, err);
    }
    if (::close(fd) != 0) write_failed(path_, errno);
    for (size_t i = written_; i < rows_.size(); ++i) line_crcs_.push_back(line_crc(rows_[i]));
    bytes_ += static_cast<int64_t>(text.size());
    written_ = rows_.size();
}

void CsvTable::sync() const {
    if (!file_current_) return;
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) write_failed(path_, errno);
    const int failed = ::fsync(fd) != 0 ? errno : 0;
    ::close(fd);
    if (failed) write_failed(path_, failed);
}

CsvTableRecord CsvTable::record() const {
    if (written_ != rows_.size() || (!rows_.empty() && !file_current_)) {
        throw std::logic_error(path_ + ": recorded with rows not flushed");
    }
    return file_current_ ? CsvTableRecord{bytes_, line_crcs_} : CsvTableRecord{};
}

void CsvTable::restore(const CsvTableRecord& record, const std::string& checkpoint) {
    const std::string at_checkpoint = "the run wrote before its checkpoint " + checkpoint;
    rows_.clear();
    written_ = 0;
    file_current_ = false;
    if (record.bytes == 0) {  // nothing written then: whatever is there now goes
        std::remove(path_.c_str());
        return;
    }
    std::error_code ec;
    const auto size = std::filesystem::file_size(path_, ec);
    if (ec || !std::filesystem::is_regular_file(path_)) {
        throw std::runtime_error(path_ + " is missing or not a regular file; " + at_checkpoint +
                                 " " + std::to_string(record.bytes) + " bytes to it");
    }
    const std::string text = read_file(path_).substr(0, static_cast<size_t>(record.bytes));
    std::vector<std::string> lines;
    for (size_t begin = 0; begin < text.size();) {
        const size_t end = text.find('\n', begin);
        if (end == std::string::npos) break;  // a torn line: reported as differing below
        lines.push_back(text.substr(begin, end - begin));
        begin = end + 1;
    }
    const size_t want = record.line_crcs.size();
    for (size_t i = 0; i < std::min(lines.size(), want); ++i) {
        if (line_crc(lines[i]) != record.line_crcs[i]) {
            throw std::runtime_error(path_ + ":" + std::to_string(i + 1) +
                                     ": differs from the line " + at_checkpoint);
        }
    }
    if (static_cast<int64_t>(size) < record.bytes || lines.size() != want) {
        throw std::runtime_error(path_ + " has " + std::to_string(size) +
                                 " bytes, fewer than the " + std::to_string(record.bytes) + " " +
                                 at_checkpoint + " (rows deleted?)");
    }
    columns_ = split(lines[0], ',');
    rows_.assign(lines.begin() + 1, lines.end());
    // Rows after the checkpoint (or a torn last one) are cut; they are computed again.
    const int fd = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0 || ::ftruncate(fd, record.bytes) != 0 || ::fsync(fd) != 0) {
        const int err = errno;
        if (fd >= 0) ::close(fd);
        write_failed(path_, err);
    }
    ::close(fd);
    written_ = rows_.size();
    file_current_ = true;
    bytes_ = record.bytes;
    line_crcs_ = record.line_crcs;
}

void CsvTable::load_existing(bool any_header) {
    // Rows of numbers (nan for metrics not defined yet), as many as the header has columns.
    const CsvData data = read_csv(path_);
    if (any_header) {
        columns_ = data.header;
    } else if (data.header != columns_) {
        throw std::runtime_error(path_ + ":1: unexpected header (want " + join(columns_, ",") +
                                 ")");
    }
    data.require_numbers(CsvNumber::kAny);
    rows_ = data.texts;
}

void CsvTable::keep_rows_until(double last) {
    std::vector<std::string> kept;
    for (const auto& r : rows_) {
        if (std::strtod(r.c_str(), nullptr) <= last) kept.push_back(r);
    }
    rows_ = std::move(kept);
}

std::vector<double> CsvTable::last_row() const {
    std::vector<double> values;
    if (rows_.empty()) return values;
    for (const auto& cell : split(rows_.back(), ','))
        values.push_back(std::strtod(cell.c_str(), nullptr));
    return values;
}

}  // namespace acerac
