// A fixed pool of worker threads that runs index ranges in parallel and waits for all of them.
// Idle threads spin briefly before blocking, so back-to-back short jobs (env steps) do not pay a
// futex wake-up each.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace acerac {

class ThreadPool {
  public:
    // num_threads <= 1 runs everything on the calling thread.
    explicit ThreadPool(int num_threads);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int num_threads() const { return num_threads_; }

    // Calls fn(i) for i in [0, n); items are split into contiguous blocks, one per thread, the
    // calling thread taking the first block. Returns when all calls have returned; rethrows the
    // first exception thrown by fn.
    void parallel_for(int n, const std::function<void(int)>& fn);
    // first() and second() as two items of parallel_for: on two threads when the pool has two
    // (first on the calling thread), one after the other otherwise. For an update's independent
    // halves (actor and critic), which must give the same results either way.
    void in_parallel(const std::function<void()>& first, const std::function<void()>& second);

  private:
    void worker_loop(int worker);

    int num_threads_;
    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable start_cv_;
    std::condition_variable done_cv_;
    const std::function<void(int)>* job_ = nullptr;
    int job_size_ = 0;
    std::atomic<long> generation_{0};
    std::atomic<int> pending_{0};
    std::atomic<bool> stopping_{false};
    std::exception_ptr error_;
};

}  // namespace acerac
