#include "acerac/core/run/run_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "acerac/core/base/run_failure.h"

namespace acerac {

namespace fs = std::filesystem;

namespace {

std::string lock_path(const std::string& run_dir) { return run_dir + "/" + kRunLockFile; }

// The pid written in the lock file (0 if unreadable). The holder writes it right after locking,
// so a reader that got there first retries briefly.
long read_pid(int fd) {
    for (int attempt = 0; attempt < 50; ++attempt) {
        char buf[32] = {0};
        const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
        if (n > 0) {
            const long pid = std::strtol(buf, nullptr, 10);
            if (pid > 0) return pid;
        }
        ::usleep(2000);
    }
    return 0;
}

[[noreturn]] void in_use(const std::string& run_dir, long pid) {
    throw std::invalid_argument("run folder '" + run_dir + "' is in use by process " +
                                (pid > 0 ? std::to_string(pid) : std::string("?")) + " (" +
                                lock_path(run_dir) + ")");
}

}  // namespace

RunLock::RunLock(const std::string& run_dir) {
    const std::string path = lock_path(run_dir);
    // O_CLOEXEC: a child program (an encoder) must not keep the run locked after we die.
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
        // A folder that cannot be written (read-only, full): the run fails, the input was fine.
        throw RunFailure("cannot create lock file " + path + ": " + std::strerror(errno));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        const long pid = err == EWOULDBLOCK ? read_pid(fd_) : 0;
        ::close(fd_);
        fd_ = -1;
        if (err == EWOULDBLOCK) in_use(run_dir, pid);
        throw RunFailure("cannot lock " + path + ": " + std::strerror(err));
    }
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::ftruncate(fd_, 0) != 0 ||
        ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
        // The lock holds without the pid; a second process then reports the holder as '?'.
    }
    remove_stale_temp_files(run_dir);
}

void RunLock::remove_stale_temp_files(const std::string& run_dir) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(run_dir, ec)) {
        const std::string name = entry.path().filename().string();
        const size_t at = name.rfind(".tmp");
        if (at == std::string::npos || at == 0 || !entry.is_regular_file(ec)) continue;
        const std::string tail = name.substr(at + 4);
        if (tail.find_first_not_of("0123456789") != std::string::npos) continue;
        fs::remove(entry.path(), ec);  // best effort: a file we cannot remove harms nothing
    }
}

RunLock::~RunLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the flock
}

long RunLock::holder(const std::string& run_dir) {
    const int fd = ::open(lock_path(run_dir).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return 0;
    long pid = 0;
    if (::flock(fd, LOCK_SH | LOCK_NB) != 0) {
        pid = errno == EWOULDBLOCK ? read_pid(fd) : 0;
        if (pid == 0) pid = -1;  // held, writer unknown
    }
    ::close(fd);
    return pid;
}

void RunLock::require_unused(const std::string& run_dir) {
    const long pid = holder(run_dir);
    if (pid != 0) in_use(run_dir, pid);
}

bool path_is_inside(const std::string& path, const std::string& dir) {
    std::error_code ec;
    const fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
    const fs::path d = fs::weakly_canonical(fs::absolute(dir), ec);
    if (ec) return false;
    auto pi = p.begin();
    for (auto di = d.begin(); di != d.end(); ++di, ++pi) {
        if (di->empty()) continue;  // the trailing "" of "a/b/"
        if (pi == p.end() || *pi != *di) return false;
    }
    return true;
}

}  // namespace acerac
