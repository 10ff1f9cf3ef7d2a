#include <plydem/solver/thread_pool.h>

namespace plydem
{
ThreadPool::ThreadPool(const unsigned int n_threads) : n(n_threads == 0 ? 1 : n_threads)
{
  for (unsigned int t = 1; t < n; ++t)
    threads.emplace_back([this, t] { worker(t); });
}

ThreadPool::~ThreadPool()
{
  {
    std::lock_guard<std::mutex> lock(mutex);
    stop = true;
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
    running = n - 1;
    ++generation;
  }
  start.notify_all();
  job(0);
  std::unique_lock<std::mutex> lock(mutex);
  done.wait(lock, [this] { return running == 0; });
  current = nullptr;
}

void
ThreadPool::worker(const unsigned int t)
{
  unsigned long seen = 0;
  for (;;)
  {
    const std::function<void(unsigned int)> *job;
    {
      std::unique_lock<std::mutex> lock(mutex);
      start.wait(lock, [&] { return stop || generation != seen; });
      if (stop)
        return;
      seen = generation;
      job = current;
    }
    (*job)(t);
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (--running == 0)
        done.notify_one();
    }
  }
}
} // namespace plydem
