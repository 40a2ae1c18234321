#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>
#include <vector>

#include "acerac/core/base/thread_pool.h"
#include "acerac/core/run/compute_threads.h"

TEST_CASE("ThreadPool calls every index exactly once and propagates exceptions", "[core]") {
    for (int threads : {1, 2, 3}) {
        acerac::ThreadPool pool(threads);
        for (int n : {0, 1, 5, 17}) {
            std::vector<std::atomic<int>> hits(n);
            for (int rep = 0; rep < 20; ++rep) pool.parallel_for(n, [&](int i) { hits[i]++; });
            for (int i = 0; i < n; ++i) REQUIRE(hits[i] == 20);
        }
        REQUIRE_THROWS_AS(pool.parallel_for(4,
                                            [](int i) {
                                                if (i == 3) throw std::runtime_error("boom");
                                            }),
                          std::runtime_error);
        // Still usable after an exception.
        std::atomic<int> count{0};
        pool.parallel_for(8, [&](int) { count++; });
        REQUIRE(count == 8);
    }
}

TEST_CASE("ThreadPool hands off back-to-back jobs (spinning) and after idle gaps (blocking)",
          "[core]") {
    for (int threads : {2, 3}) {
        acerac::ThreadPool pool(threads);
        std::vector<std::atomic<int>> hits(threads);
        // Thousands of tiny jobs: workers catch each one while still spinning.
        for (int rep = 0; rep < 5000; ++rep) pool.parallel_for(threads, [&](int i) { hits[i]++; });
        // Gaps longer than the spin: workers block and must be woken.
        for (int rep = 0; rep < 20; ++rep) {
            std::this_thread::sleep_for(std::chrono::microseconds(500));
            pool.parallel_for(threads, [&](int i) { hits[i]++; });
        }
        // A worker slower than the caller's spin: the caller must block until it is done.
        pool.parallel_for(threads, [&](int i) {
            if (i == threads - 1) std::this_thread::sleep_for(std::chrono::milliseconds(2));
            hits[i]++;
        });
        for (int i = 0; i < threads; ++i) CHECK(hits[i] == 5021);
    }
}

TEST_CASE("configure_compute_threads leaves one OpenBLAS thread for any update_threads", "[core]") {
    if (acerac::blas_threads() < 0 || std::getenv("OPENBLAS_NUM_THREADS") != nullptr) {
        WARN("not on OpenBLAS or OPENBLAS_NUM_THREADS set: nothing to check");
        return;
    }
    for (int update_threads : {1, 2}) {
        acerac::set_blas_threads(2);
        acerac::configure_compute_threads(update_threads);
        REQUIRE(acerac::blas_threads() == 1);
    }
}
