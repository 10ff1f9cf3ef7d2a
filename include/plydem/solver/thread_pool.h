#pragma once
/**
 * @file
 * A persistent pool of worker threads for the phases of the explicit step: run(job)
 * calls job(t) for t = 0 .. n-1, job(0) on the calling thread, and returns when all
 * have finished. Persistent threads keep the per-step cost to a wake-up.
 */
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace plydem
{
class ThreadPool
{
public:
  explicit ThreadPool(unsigned int n_threads);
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

private:
  void
  worker(unsigned int t);

  unsigned int n;
  std::vector<std::thread> threads;
  std::mutex mutex;
  std::condition_variable start, done;
  const std::function<void(unsigned int)> *current = nullptr;
  unsigned long generation = 0;
  unsigned int running = 0;
  bool stop = false;
};
} // namespace plydem
