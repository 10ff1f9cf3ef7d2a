#pragma once
/**
 * @file
 * A persistent pool of worker threads for the phases of the explicit step: run(job)
 * calls job(t) for t = 0 .. n-1, job(0) on the calling thread, and returns when all
 * have finished, rethrowing on the caller the first exception a job threw. Persistent threads keep
 * the per-step cost to a wake-up; the threads spin for a short while (spin_time) before they sleep,
 * so that phases that follow each other closely cost no wake-up at all.
 */
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace plydem
{
class ThreadPool
{
public:
  /// @p n_threads threads; they spin between jobs only when @p cores (the cores this
  /// pool may count on) are at least as many.
  ThreadPool(unsigned int n_threads, unsigned int cores);
  ~ThreadPool();
  ThreadPool(const ThreadPool &) = delete;
  ThreadPool &
  operator=(const ThreadPool &) = delete;

  unsigned int
  size() const
  {
    return n;
  }

  void
  run(const std::function<void(unsigned int)> &job);

  /// How long a thread spins for the next job, or the caller for the others to finish,
  /// before it sleeps: a few phases of a step (bench/run.sh, doc/performance.md).
  static constexpr std::chrono::microseconds spin_time{200};

private:
  void
  worker(unsigned int t);
  /// job(t), an exception kept in `failure` (the first one of a run).
  void
  call(const std::function<void(unsigned int)> &job, unsigned int t);

  unsigned int n;
  std::vector<std::thread> threads;
  std::chrono::microseconds spin; ///< spin_time, or 0 with more threads than cores

public:
  /// The cores this process may run on (its affinity mask; the machine's where unknown).
  static unsigned int
  usable_cores();

private:
  std::mutex mutex;
  std::condition_variable start, done;
  const std::function<void(unsigned int)> *current = nullptr;
  std::atomic<unsigned long> generation{0};
  std::atomic<unsigned int> running{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure; ///< under the mutex
};

/**
 * Indices [0, n) that two threads take one at a time, one from the front and the other
 * from the back, until they meet: the work between two threads' fixed shares goes to
 * whichever is ahead (a core that another job slows takes less of it). Each index is
 * taken exactly once; reset() before the phase, by the thread that runs the pool.
 */
class TwoEndedClaims
{
public:
  /// Makes [0, @p n) available again.
  void
  reset(unsigned int n)
  {
    ends.store(std::uint64_t(n), std::memory_order_relaxed);
  }

  /// Calls @p f(k) for each index this thread takes, from the front or the back, until
  /// none is left.
  template <typename F>
  void
  take_each(const bool from_front, const F &f)
  {
    for (int k; (k = take(from_front)) >= 0;)
      f(static_cast<unsigned int>(k));
  }

private:
  /// (front << 32) | back: the indices [front, back) are left.
  alignas(64) std::atomic<std::uint64_t> ends{0};

  /// The next index from the front or the back, or -1 when none is left.
  int
  take(const bool front)
  {
    std::uint64_t now = ends.load(std::memory_order_relaxed);
    for (;;)
    {
      const std::uint64_t f = now >> 32, b = now & 0xffffffffu;
      if (f >= b)
        return -1;
      const std::uint64_t next = front ? ((f + 1) << 32) | b : (f << 32) | (b - 1);
      if (ends.compare_exchange_weak(now, next, std::memory_order_relaxed))
        return static_cast<int>(front ? f : b - 1);
    }
  }
};
} // namespace plydem
