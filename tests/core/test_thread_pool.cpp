#include <atomic>
#include <catch2/catch.hpp>
#include <stdexcept>
#include <vector>

#include "acerac/core/thread_pool.h"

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
