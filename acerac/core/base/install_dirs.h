// Where the files acerac ships (robot models, per-env config files) are found. The program runs
// either from the build tree, where they are read in place in the source tree, or installed
// (`cmake --install`), where they live under <prefix>/share/acerac next to <prefix>/bin/acerac.
#pragma once

#include <string>

namespace acerac {

// The running executable, and its folder ("" if /proc/self/exe cannot be read).
std::string executable_path();
std::string executable_dir();

// <prefix>/share/acerac/<subdir> when the running program is installed there and that folder
// exists, else source_dir (the folder in the source tree the build was configured from).
std::string shipped_data_dir(const std::string& subdir, const std::string& source_dir);

}  // namespace acerac
