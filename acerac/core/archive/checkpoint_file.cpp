#include "acerac/core/archive/checkpoint_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "acerac/core/base/memory_budget.h"

namespace acerac {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void unreadable(const std::string& path, const std::string& why) {
    throw std::runtime_error("cannot read checkpoint " + path + ": " + why);
}

// The bytes of a regular file, after its size is checked against the memory available (a FIFO
// would hang the read, /dev/zero would never end it).
std::string read_regular_file(const std::string& path) {
    std::error_code ec;
    const fs::file_status status = fs::status(path, ec);  // follows symbolic links
    if (ec) unreadable(path, ec.message());
    if (!fs::is_regular_file(status)) unreadable(path, "not a regular file");
    const uintmax_t size = fs::file_size(path, ec);
    if (ec) unreadable(path, ec.message());
    // The bytes, then the tensors built from them.
    require_memory(2.0 * static_cast<double>(size), "checkpoint " + path,
                   "twice its " + format_bytes(static_cast<double>(size)) + " on disk");
    std::ifstream in(path, std::ios::binary);
    if (!in) unreadable(path, std::strerror(errno));
    std::string bytes(size, '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (static_cast<uintmax_t>(in.gcount()) != size || in.peek() != EOF) {
        unreadable(path, "it changed size while being read");
    }
    return bytes;
}

}  // namespace

TensorArchive load_checkpoint_bytes(const std::string& bytes, const std::string& name) {
    if (bytes.compare(0, 4, "PK\x03\x04", 4) == 0) {
        throw std::runtime_error(
            "checkpoint " + name +
            " is in the torch-zip format of acerac before 2026-12-22, which this version does not "
            "read (docs/checkpoints.md#older-checkpoints): finish that run with the acerac that "
            "wrote it, or start it again");
    }
    return TensorArchive::from_bytes(bytes, name);
}

TensorArchive load_checkpoint(const std::string& path) {
    return load_checkpoint_bytes(read_regular_file(path), path);
}

std::string previous_checkpoint_path(const std::string& path) {
    const std::string ext = ".pt";
    const bool pt = path.size() >= ext.size() && path.compare(path.size() - 3, 3, ext) == 0;
    return (pt ? path.substr(0, path.size() - 3) : path) + ".prev.pt";
}

}  // namespace acerac
