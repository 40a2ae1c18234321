// Thread settings for LibTorch and OpenBLAS. On 2 cores, LibTorch intra-op threads plus OpenBLAS
// threads oversubscribe the machine (docs/performance.md#threads: 1.5-5x slower updates with long
// tails); the fast layout is one LibTorch thread and one OpenBLAS thread per stream of independent
// work.
#pragma once

namespace acerac {

// One LibTorch intra-op thread and one OpenBLAS thread, whatever `update_threads` is: a run uses
// exactly the `update_threads` cores its agent's own threads take. OPENBLAS_NUM_THREADS, when
// set, wins.
void configure_compute_threads(int update_threads);

// OpenBLAS's thread count, or -1 when LibTorch does not run on OpenBLAS.
int blas_threads();

// Sets OpenBLAS's thread count (benchmarks compare layouts); false when not on OpenBLAS.
bool set_blas_threads(int threads);

}  // namespace acerac
