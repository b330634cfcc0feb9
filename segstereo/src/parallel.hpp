// Deterministic fork-join helpers (internal). Work is split into fixed
// pieces whose results do not depend on the thread count; exceptions thrown
// by any piece reach the caller. Starting a thread can fail (the process's
// thread or memory limits): the helpers then join the threads they started
// (a joinable std::thread destroyed would std::terminate the process) and
// throw std::system_error saying which thread could not start.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <exception>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

namespace segstereo::detail {

// The error for a thread that could not start: `index` (1-based) of `count`
// threads in all, the caller's included.
inline std::system_error ThreadStartError(const std::system_error& e, std::size_t index, std::size_t count) {
  return std::system_error(e.code(), "could not start thread " + std::to_string(index) + " of " +
                                         std::to_string(count) +
                                         " (the process's thread or memory limits allow fewer; use fewer threads)");
}

// Threads that are joined when this goes out of scope, also when an
// exception leaves the scope (a started piece may still be running then).
class JoinedThreads {
 public:
  explicit JoinedThreads(std::size_t capacity) { threads_.reserve(capacity); }
  JoinedThreads(const JoinedThreads&) = delete;
  JoinedThreads& operator=(const JoinedThreads&) = delete;
  ~JoinedThreads() { Join(); }

  // Starts f on a new thread, thread `index` of `count` for the error
  // message (ThreadStartError) if it cannot start.
  template <class F>
  void Start(F&& f, std::size_t index, std::size_t count) {
    try {
      threads_.emplace_back(std::forward<F>(f));
    } catch (const std::system_error& e) {
      throw ThreadStartError(e, index, count);
    }
  }
  void Join() {
    for (std::thread& t : threads_)
      if (t.joinable()) t.join();
  }

 private:
  std::vector<std::thread> threads_;
};

// Runs a() and b(), on two threads when `parallel`.
template <class A, class B>
void RunPair(bool parallel, A&& a, B&& b) {
  if (!parallel) {
    a();
    b();
    return;
  }
  std::exception_ptr err;
  std::thread th;
  try {
    th = std::thread([&] {
      try {
        b();
      } catch (...) {
        err = std::current_exception();
      }
    });
  } catch (const std::system_error& e) {
    throw ThreadStartError(e, 2, 2);
  }
  try {
    a();
  } catch (...) {
    th.join();
    throw;
  }
  th.join();
  if (err) std::rethrow_exception(err);
}

// Calls fn(begin, end, piece) over [0, n) split into min(threads, n)
// contiguous pieces (never more threads than items).
template <class F>
void ParallelFor(int threads, std::size_t n, F&& fn) {
  const std::size_t pieces =
      std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(std::max(threads, 1)), n));
  if (pieces == 1) {
    fn(std::size_t{0}, n, std::size_t{0});
    return;
  }
  std::vector<std::exception_ptr> errors(pieces);
  const std::size_t chunk = (n + pieces - 1) / pieces;
  JoinedThreads pool(pieces - 1);  // after `errors`: joined before it goes
  for (std::size_t p = 1; p < pieces; ++p)
    pool.Start(
        [&, p] {
          try {
            fn(std::min(n, p * chunk), std::min(n, (p + 1) * chunk), p);
          } catch (...) {
            errors[p] = std::current_exception();
          }
        },
        p + 1, pieces);
  try {
    fn(std::size_t{0}, std::min(n, chunk), std::size_t{0});
  } catch (...) {
    errors[0] = std::current_exception();
  }
  pool.Join();
  for (auto& e : errors)
    if (e) std::rethrow_exception(e);
}

// A fixed team of threads for many short parallel steps (thread start-up,
// tens of microseconds, would exceed a step's work). Run(n, fn) calls fn(k,
// worker) for every k in [0, n), each exactly once, handed out one at a time
// (the items' costs vary a lot); the caller's thread is worker 0 and Run
// returns when all are done. Which worker runs an item must not affect the
// result (the callers write only to the item's own slots).
class Team {
 public:
  // If a thread cannot start, the ones started are stopped and joined, and
  // std::system_error (ThreadStartError) leaves the constructor.
  explicit Team(int threads) : size_(std::max(1, threads)) {
    pool_.reserve(static_cast<std::size_t>(size_ - 1));
    try {
      for (int t = 1; t < size_; ++t) pool_.emplace_back([this, t] { Work(t); });
    } catch (const std::system_error& e) {
      Stop();
      throw ThreadStartError(e, pool_.size() + 2, static_cast<std::size_t>(size_));
    } catch (...) {
      Stop();
      throw;
    }
  }
  Team(const Team&) = delete;
  Team& operator=(const Team&) = delete;
  ~Team() { Stop(); }
  int size() const { return size_; }

  template <class F>
  void Run(std::size_t n, F&& fn) {
    if (size_ == 1 || n <= 1) {
      for (std::size_t k = 0; k < n; ++k) fn(k, 0);
      return;
    }
    Job job(n, [&fn](std::size_t k, int w) { fn(k, w); });
    job_.store(&job, std::memory_order_relaxed);
    busy_.store(size_ - 1, std::memory_order_relaxed);
    Publish();  // publishes job_ and busy_
    Drain(&job, 0);
    // Every worker checks out of every job, so none can still hold `job`
    // when it goes out of scope, and none misses the next one.
    while (busy_.load(std::memory_order_acquire) > 0) Pause();
    if (job.error) std::rethrow_exception(job.error);
  }

 private:
  struct Job {
    std::size_t n;
    std::function<void(std::size_t, int)> fn;
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr error;
    Job(std::size_t count, std::function<void(std::size_t, int)> f) : n(count), fn(std::move(f)) {}
  };

  static void Pause() { std::this_thread::yield(); }

  void Stop() {
    stop_.store(true, std::memory_order_release);
    Publish();
    for (auto& t : pool_) t.join();
  }

  static void Drain(Job* job, int worker) {
    for (;;) {
      const std::size_t k = job->next.fetch_add(1, std::memory_order_relaxed);
      if (k >= job->n) return;
      try {
        if (!job->failed.load(std::memory_order_relaxed)) job->fn(k, worker);
      } catch (...) {
        if (!job->failed.exchange(true)) job->error = std::current_exception();
      }
    }
  }

  void Publish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      generation_.fetch_add(1, std::memory_order_acq_rel);
    }
    wake_.notify_all();
  }

  void Work(int worker) {
    std::uint64_t seen = 0;
    for (;;) {
      // Steps come in quick succession: spin a little, then sleep (an idle
      // team must not hold a CPU).
      std::uint64_t g = seen;
      for (int spin = 0; spin < 2000 && (g = generation_.load(std::memory_order_acquire)) == seen; ++spin) Pause();
      if (g == seen) {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return (g = generation_.load(std::memory_order_acquire)) != seen; });
      }
      seen = g;
      if (stop_.load(std::memory_order_acquire)) return;
      Drain(job_.load(std::memory_order_relaxed), worker);
      busy_.fetch_sub(1, std::memory_order_acq_rel);
    }
  }

  int size_;
  std::vector<std::thread> pool_;
  std::atomic<std::uint64_t> generation_{0};
  std::atomic<int> busy_{0};
  std::atomic<bool> stop_{false};
  std::atomic<Job*> job_{nullptr};
  std::mutex mutex_;
  std::condition_variable wake_;
};

}  // namespace segstereo::detail
