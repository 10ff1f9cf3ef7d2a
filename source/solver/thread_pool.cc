#include <plydem/solver/thread_pool.h>

#ifdef __linux__
#include <sched.h>
#endif

#include <algorithm>
#include <chrono>
#include <thread>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace plydem
{
namespace
{
/// One short wait in a spin loop (the processor's hint that this is a spin).
inline void
relax()
{
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

/// Spins until @p done() holds or @p limit has passed; returns whether it holds.
template <typename Done>
bool
spin_until(const Done &done, const std::chrono::microseconds limit)
{
  if (limit.count() == 0)
    return done();
  const auto end = std::chrono::steady_clock::now() + limit;
  for (unsigned int k = 1;; ++k)
  {
    if (done())
      return true;
    relax();
    // The clock every 64 turns: reading it costs more than a turn.
    if (k % 64 == 0 && std::chrono::steady_clock::now() > end)
      return done();
  }
}
} // namespace

unsigned int
ThreadPool::usable_cores()
{
#ifdef __linux__
  cpu_set_t set;
  if (sched_getaffinity(0, sizeof set, &set) == 0)
    return std::max(1, CPU_COUNT(&set));
#endif
  return std::max(1u, std::thread::hardware_concurrency());
}

ThreadPool::ThreadPool(const unsigned int n_threads, const unsigned int cores)
    : n(n_threads == 0 ? 1 : n_threads),
      // Spinning only pays while every thread has a core of its own; with more threads
      // than cores a spinning thread takes the core a working one needs.
      spin(n <= cores ? spin_time : std::chrono::microseconds(0))
{
  for (unsigned int t = 1; t < n; ++t)
    threads.emplace_back([this, t] { worker(t); });
}

ThreadPool::~ThreadPool()
{
  {
    std::lock_guard<std::mutex> lock(mutex);
    stop.store(true);
  }
  start.notify_all();
  for (auto &t : threads)
    t.join();
}

void
ThreadPool::run(const std::function<void(unsigned int)> &job)
{
  if (n == 1)
  {
    job(0);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    current = &job;
    running.store(n - 1);
    generation.fetch_add(1);
  }
  start.notify_all();
  call(job, 0);
  // The other threads' shares end about when this one's does: spin a little before
  // sleeping (a wake-up costs tens of microseconds, more on a virtual machine).
  const auto finished = [this] { return running.load() == 0; };
  std::unique_lock<std::mutex> lock(mutex, std::defer_lock);
  if (!spin_until(finished, spin))
  {
    lock.lock();
    done.wait(lock, finished);
  }
  else
    lock.lock();
  // Every thread is done with the job: the first failure is the caller's.
  const std::exception_ptr e = std::exchange(failure, nullptr);
  lock.unlock();
  if (e)
    std::rethrow_exception(e);
}

void
ThreadPool::call(const std::function<void(unsigned int)> &job, const unsigned int t)
{
  try
  {
    job(t);
  }
  catch (...)
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (!failure)
      failure = std::current_exception();
  }
}

void
ThreadPool::worker(const unsigned int t)
{
  unsigned long seen = 0;
  for (;;)
  {
    // The phases of a step follow each other within microseconds: spin for the next
    // before sleeping.
    const auto ready = [&] { return stop.load() || generation.load() != seen; };
    if (!spin_until(ready, spin))
    {
      std::unique_lock<std::mutex> lock(mutex);
      start.wait(lock, ready);
    }
    if (stop.load())
      return;
    const std::function<void(unsigned int)> *job;
    {
      std::lock_guard<std::mutex> lock(mutex);
      seen = generation.load();
      job = current;
    }
    call(*job, t);
    if (running.fetch_sub(1) == 1)
    {
      std::lock_guard<std::mutex> lock(mutex);
      done.notify_one();
    }
  }
}
} // namespace plydem
