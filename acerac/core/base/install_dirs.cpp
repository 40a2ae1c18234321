#include "acerac/core/base/install_dirs.h"

#include <filesystem>
#include <system_error>

namespace fs = std::filesystem;

namespace acerac {

std::string executable_path() {
    std::error_code error;
    const fs::path exe = fs::read_symlink("/proc/self/exe", error);
    return error ? std::string() : exe.string();
}

std::string executable_dir() {
    const std::string exe = executable_path();
    return exe.empty() ? exe : fs::path(exe).parent_path().string();
}

std::string shipped_data_dir(const std::string& subdir, const std::string& source_dir) {
    const std::string bin = executable_dir();
    if (!bin.empty()) {
        const fs::path installed = fs::path(bin).parent_path() / "share" / "acerac" / subdir;
        std::error_code error;
        if (fs::is_directory(installed, error)) return installed.string();
    }
    return source_dir;
}

}  // namespace acerac
