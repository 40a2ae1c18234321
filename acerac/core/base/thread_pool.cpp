#include "acerac/core/base/thread_pool.h"

#include <chrono>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace acerac {

namespace {

// Block [begin, end) of n items for part p of parts.
void block_range(int n, int parts, int p, int* begin, int* end) {
    *begin = static_cast<int>(static_cast<long>(n) * p / parts);
    *end = static_cast<int>(static_cast<long>(n) * (p + 1) / parts);
}

// A job is often a 50-200 us env step: waking a thread blocked on a condition variable costs
// tens of microseconds in these VMs, so both sides spin this long before blocking.
constexpr auto kSpin = std::chrono::microseconds(100);

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
    _mm_pause();
#endif
}

// Spins until done() or the spin budget is spent; true if done() became true.
template <typename Done>
bool spin_until(Done&& done) {
    const auto deadline = std::chrono::steady_clock::now() + kSpin;
    for (int i = 0;; ++i) {
        if (done()) return true;
        if ((i & 63) == 63 && std::chrono::steady_clock::now() > deadline) return false;
        cpu_relax();
    }
}

}  // namespace

ThreadPool::ThreadPool(int num_threads) : num_threads_(num_threads < 1 ? 1 : num_threads) {
    for (int w = 1; w < num_threads_; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_.store(true);
    }
    start_cv_.notify_all();
    for (auto& t : workers_) t.join();
}

void ThreadPool::parallel_for(int n, const std::function<void(int)>& fn) {
    if (num_threads_ == 1 || n <= 1) {
        for (int i = 0; i < n; ++i) fn(i);
        return;
    }
    {
        // Published under the mutex so that a worker about to block cannot miss it.
        std::lock_guard<std::mutex> lock(mutex_);
        job_ = &fn;
        job_size_ = n;
        error_ = nullptr;
        pending_.store(num_threads_ - 1);
        generation_.fetch_add(1, std::memory_order_release);
    }
    start_cv_.notify_all();
    std::exception_ptr mine;
    try {
        int begin, end;
        block_range(n, num_threads_, 0, &begin, &end);
        for (int i = begin; i < end; ++i) fn(i);
    } catch (...) {
        mine = std::current_exception();
    }
    auto all_done = [this] { return pending_.load(std::memory_order_acquire) == 0; };
    if (!spin_until(all_done)) {
        std::unique_lock<std::mutex> lock(mutex_);
        done_cv_.wait(lock, all_done);
    }
    std::lock_guard<std::mutex> lock(mutex_);  // error_ is written under the mutex
    job_ = nullptr;
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
}

void ThreadPool::worker_loop(int worker) {
    long seen = 0;
    for (;;) {
        auto has_work = [&] {
            return stopping_.load() || generation_.load(std::memory_order_acquire) != seen;
        };
        const std::function<void(int)>* job;
        int n;
        if (!spin_until(has_work)) {
            std::unique_lock<std::mutex> lock(mutex_);
            start_cv_.wait(lock, has_work);
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (stopping_.load()) return;
            seen = generation_.load();
            job = job_;
            n = job_size_;
        }
        std::exception_ptr err;
        try {
            int begin, end;
            block_range(n, num_threads_, worker, &begin, &end);
            for (int i = begin; i < end; ++i) (*job)(i);
        } catch (...) {
            err = std::current_exception();
        }
        if (err) {
            std::lock_guard<std::mutex> lock(mutex_);
            if (!error_) error_ = err;
        }
        if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
            // The caller may be blocked (its spin ran out): wake it under the mutex.
            std::lock_guard<std::mutex> lock(mutex_);
            done_cv_.notify_one();
        }
    }
}

void ThreadPool::in_parallel(const std::function<void()>& first,
                             const std::function<void()>& second) {
    parallel_for(2, [&](int half) { half == 0 ? first() : second(); });
}

}  // namespace acerac
