#include "tablegrasp/core/thread_pool.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "tablegrasp/core/errors.hpp"
#include "tablegrasp/core/params.hpp"

namespace tablegrasp {

namespace {
// A frame's stages hand out jobs a fraction of a millisecond apart, and waking a sleeping thread
// takes about as long on a virtual machine. So a worker watches for the next job this long before
// it sleeps, and the caller watches for the workers' end as long before it sleeps.
constexpr auto kSpin = std::chrono::microseconds(300);

// Calls `ready` until it returns true or kSpin has passed; true when it did.
template <class Ready>
bool spin_until(const Ready& ready) {
  const auto until = std::chrono::steady_clock::now() + kSpin;
  for (int k = 0;; ++k) {
    if (ready()) return true;
    if ((k & 63) == 63 && std::chrono::steady_clock::now() > until) return false;
  }
}
}  // namespace

// What the caller and the workers share. A job is published under the mutex with a new
// generation; each worker takes part in every generation once. The caller returns only when every
// task is done and every worker has left the job, so the next job never meets a worker of the last.
// generation and active change under the mutex only; they are atomic so that spinning may read them.
struct ThreadPool::Shared {
  std::mutex mutex;
  std::condition_variable wake, finished;
  std::vector<std::thread> workers;
  std::atomic<std::uint64_t> generation{0};
  bool stopping = false;
  std::atomic<int> active{0};  // workers inside the current job
  // The current job.
  void (*call)(void*, int) = nullptr;
  void* task = nullptr;
  int count = 0;
  std::atomic<int> next{0};
  std::exception_ptr error;

  // Takes tasks until none is left.
  void execute(void (*job_call)(void*, int), void* job_task, int job_count) {
    for (int k; (k = next.fetch_add(1, std::memory_order_relaxed)) < job_count;) {
      try {
        job_call(job_task, k);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
      }
    }
  }

  void work() {
    std::uint64_t seen = 0;
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      if (generation == seen && !stopping) {
        lock.unlock();
        spin_until([&] { return generation.load(std::memory_order_acquire) != seen; });
        lock.lock();
      }
      wake.wait(lock, [&] { return stopping || generation != seen; });
      if (stopping) return;
      seen = generation;
      ++active;
      const auto job_call = call;
      void* const job_task = task;
      const int job_count = count;
      lock.unlock();
      execute(job_call, job_task, job_count);
      lock.lock();
      if (--active == 0) finished.notify_all();
    }
  }
};

int ThreadPool::resolve(int threads, std::string_view name) {
  if (threads < 0 || threads > kMaxThreads)
    check::fail(name, threads, "must be in [0, " + std::to_string(kMaxThreads) + "] (0: every core)");
  if (threads > 0) return threads;
  return int(std::clamp(std::thread::hardware_concurrency(), 1u, unsigned(kMaxThreads)));
}

ThreadPool::ThreadPool(int threads) : size_(resolve(threads)), shared_(std::make_unique<Shared>()) {
  shared_->workers.reserve(std::size_t(size_ - 1));
  for (int k = 1; k < size_; ++k) shared_->workers.emplace_back([s = shared_.get()] { s->work(); });
}

ThreadPool::ThreadPool(ThreadPool&& other) noexcept = default;

ThreadPool& ThreadPool::operator=(ThreadPool&& other) noexcept {
  std::swap(size_, other.size_);  // `other` stops this pool's old threads when it goes
  std::swap(shared_, other.shared_);
  return *this;
}

ThreadPool::~ThreadPool() {
  if (!shared_) return;  // moved from
  {
    const std::lock_guard<std::mutex> lock(shared_->mutex);
    shared_->stopping = true;
  }
  shared_->wake.notify_all();
  for (std::thread& t : shared_->workers) t.join();
}

void ThreadPool::run_erased(int count, void (*call)(void*, int), void* task) {
  Shared& s = *shared_;
  {
    // A worker that woke too late for the last job may still be in it, holding its task count:
    // the job is replaced only when none is.
    std::unique_lock<std::mutex> lock(s.mutex);
    s.finished.wait(lock, [&] { return s.active == 0; });
    s.call = call;
    s.task = task;
    s.count = count;
    s.next.store(0, std::memory_order_relaxed);
    s.error = nullptr;
    ++s.generation;
  }
  s.wake.notify_all();
  s.execute(call, task, count);
  spin_until([&] { return s.active.load(std::memory_order_acquire) == 0; });
  std::unique_lock<std::mutex> lock(s.mutex);
  // Every task has been taken once the caller's execute returns; wait for the workers still in it.
  s.finished.wait(lock, [&] { return s.active == 0; });
  if (s.error) std::rethrow_exception(std::exchange(s.error, nullptr));
}

}  // namespace tablegrasp
