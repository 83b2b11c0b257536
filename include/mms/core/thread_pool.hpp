// mms/core/thread_pool.hpp — a small fixed pool of worker threads for data-parallel loops.
//
// Used to score an optimizer's population (paper section 5: one rollout per individual) on a few
// cores. Threads are created once, in the constructor; `parallel_for` hands out indices and
// blocks until all are done, so no thread is created and nothing is allocated per call. Results
// depend on the thread count only if the loop body makes them depend on it: write output i from
// input i alone and any number of threads gives bit-identical results.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

#include "mms/core/error.hpp"

namespace mms {

class ThreadPool {
public:
    /// A pool of `threads` workers in total, the calling thread included (so `threads == 1`
    /// creates no thread and runs every loop inline). 0 means std::thread::hardware_concurrency().
    explicit ThreadPool(std::size_t threads = 0)
    {
        if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
        MMS_CHECK(threads <= 1024, "ThreadPool: thread count must be <= 1024, got ", threads);
        size_ = threads;
        workers_.reserve(threads - 1);
        for (std::size_t w = 1; w < threads; ++w) workers_.emplace_back([this, w] { run(w); });
    }

    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    ~ThreadPool()
    {
        {
            std::lock_guard lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (auto& t : workers_) t.join();
    }

    /// Number of threads that run loop bodies (the caller included).
    [[nodiscard]] std::size_t size() const noexcept { return size_; }

    /// Calls body(i, worker) for every i in [0, n), spread over the pool; `worker` in [0, size())
    /// identifies the thread (for per-thread scratch). Blocks until all calls returned. The first
    /// exception thrown by a body is rethrown here (the remaining indices are skipped). Calls
    /// from several threads are serialised; a nested call from inside a body runs inline.
    template <class Body>
    void parallel_for(std::size_t n, Body&& body)
    {
        using B = std::remove_reference_t<Body>;
        if (n == 0) return;
        if (size_ == 1 || n == 1 || inside_pool()) {
            for (std::size_t i = 0; i < n; ++i) body(i, inside_worker_index());
            return;
        }
        std::lock_guard caller(call_mutex_);
        {
            std::lock_guard lock(mutex_);
            job_.body = const_cast<void*>(static_cast<const void*>(std::addressof(body)));
            job_.call = [](void* b, std::size_t i, std::size_t w) { (*static_cast<B*>(b))(i, w); };
            job_.n = n;
            next_.store(0, std::memory_order_relaxed);
            busy_ = workers_.size();
            error_ = nullptr;
            ++epoch_;
        }
        wake_.notify_all();
        work(0);
        std::unique_lock lock(mutex_);
        done_.wait(lock, [this] { return busy_ == 0; });
        job_ = {};
        if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
    }

private:
    struct Job {
        void* body = nullptr;
        void (*call)(void*, std::size_t, std::size_t) = nullptr;
        std::size_t n = 0;
    };

    static std::size_t& worker_slot() noexcept
    {
        thread_local std::size_t slot = 0; // 0: not inside a pool body; else worker index + 1
        return slot;
    }
    static bool inside_pool() noexcept { return worker_slot() != 0; }
    static std::size_t inside_worker_index() noexcept
    {
        return inside_pool() ? worker_slot() - 1 : 0;
    }

    void work(std::size_t w)
    {
        worker_slot() = w + 1;
        for (;;) {
            const std::size_t i = next_.fetch_add(1, std::memory_order_relaxed);
            if (i >= job_.n) break;
            try {
                job_.call(job_.body, i, w);
            } catch (...) {
                std::lock_guard lock(mutex_);
                if (!error_) error_ = std::current_exception();
                next_.store(job_.n, std::memory_order_relaxed); // skip the rest
            }
        }
        worker_slot() = 0;
    }

    void run(std::size_t w)
    {
        std::size_t seen = 0;
        for (;;) {
            {
                std::unique_lock lock(mutex_);
                wake_.wait(lock, [&] { return stop_ || epoch_ != seen; });
                if (stop_) return;
                seen = epoch_;
            }
            work(w);
            {
                std::lock_guard lock(mutex_);
                --busy_;
            }
            done_.notify_one();
        }
    }

    std::size_t size_ = 1;
    std::vector<std::thread> workers_;
    std::mutex call_mutex_;
    std::mutex mutex_;
    std::condition_variable wake_;
    std::condition_variable done_;
    Job job_;
    std::atomic<std::size_t> next_{0};
    std::size_t busy_ = 0;
    std::size_t epoch_ = 0;
    bool stop_ = false;
    std::exception_ptr error_;
};

} // namespace mms
