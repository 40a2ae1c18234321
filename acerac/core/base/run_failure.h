// An error that ends a correctly configured run: a write that failed (full disk, file size limit,
// I/O error) or a number that became non-finite. The CLI exits 1 with its one-line message (exit
// 2 is for bad input); what was written before it (checkpoint, results) is intact.
#pragma once

#include <stdexcept>

namespace acerac {

struct RunFailure : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace acerac
