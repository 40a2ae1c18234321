#include "acerac/core/run/compute_threads.h"

#include <ATen/Parallel.h>
#include <dlfcn.h>

#include <cstdlib>

namespace acerac {

namespace {

// Looked up at run time: libblas.so.3 is whichever BLAS Debian's alternatives point to, and only
// OpenBLAS has these (the reference BLAS is single-threaded anyway).
using SetThreads = void (*)(int);
using GetThreads = int (*)();

SetThreads openblas_set() {
    return reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
}
GetThreads openblas_get() {
    return reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
}

}  // namespace

void configure_compute_threads(int /*update_threads*/) {
    at::set_num_threads(1);
    // Always one BLAS thread: with update_threads 1 (a run per core, as scripts/sweep runs them)
    // OpenBLAS's default pool kept a second thread spinning in sched_yield and two such runs on
    // 2 cores got 40 and 49 steps/s instead of 77 and 84 (docs/performance.md#threads).
    if (std::getenv("OPENBLAS_NUM_THREADS") == nullptr) {
        if (SetThreads set = openblas_set()) set(1);
    }
}

bool set_blas_threads(int threads) {
    SetThreads set = openblas_set();
    if (set) set(threads);
    return set != nullptr;
}

int blas_threads() {
    GetThreads get = openblas_get();
    return get ? get() : -1;
}

}  // namespace acerac
