#include "acerac/core/run_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "acerac/core/csv_reader.h"
#include "acerac/core/run_failure.h"
#include "acerac/core/strings.h"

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

void AtomicFile::write(const void* data, size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd_, p, size);
        if (n < 0 && errno == EINTR) continue;
        // SIGXFSZ ignored (the CLI does), a write past the file size limit fails with EFBIG.
        if (n <= 0) fail(n < 0 ? errno : ENOSPC);
        p += n;
        size -= static_cast<size_t>(n);
    }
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
    for (const auto& n : names) {
        columns_.push_back(n);
        for (auto& r : rows_) r += ",nan";
    }
}

void CsvTable::flush() const {
    std::string text = join(columns_, ",") + "\n";
    for (const auto& r : rows_) text += r + "\n";
    write_file_atomic(path_, text);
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
