#include "acerac/core/thread_pool.h"

namespace acerac {

namespace {
// Block [begin, end) of n items for part p of parts.
void block_range(int n, int parts, int p, int* begin, int* end) {
    *begin = static_cast<int>(static_cast<long>(n) * p / parts);
    *end = static_cast<int>(static_cast<long>(n) * (p + 1) / parts);
}
}  // namespace

ThreadPool::ThreadPool(int num_threads) : num_threads_(num_threads < 1 ? 1 : num_threads) {
    for (int w = 1; w < num_threads_; ++w) workers_.emplace_back([this, w] { worker_loop(w); });
}

ThreadPool::~ThreadPool() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        stopping_ = true;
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
        std::lock_guard<std::mutex> lock(mutex_);
        job_ = &fn;
        job_size_ = n;
        pending_ = num_threads_ - 1;
        error_ = nullptr;
        ++generation_;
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
    std::unique_lock<std::mutex> lock(mutex_);
    done_cv_.wait(lock, [this] { return pending_ == 0; });
    job_ = nullptr;
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
}

void ThreadPool::worker_loop(int worker) {
    long seen = 0;
    for (;;) {
        const std::function<void(int)>* job;
        int n;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            start_cv_.wait(lock, [&] { return stopping_ || generation_ != seen; });
            if (stopping_) return;
            seen = generation_;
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
        {
            std::lock_guard<std::mutex> lock(mutex_);
            if (err && !error_) error_ = err;
            if (--pending_ == 0) done_cv_.notify_one();
        }
    }
}

}  // namespace acerac
