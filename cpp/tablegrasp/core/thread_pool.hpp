#pragma once
// A fixed set of worker threads that the pipeline's stages hand row bands (or objects) to. The
// threads start once and wait between frames, so a frame costs no thread creation and no
// allocation. Results never depend on the thread count: every stage splits its work so that each
// piece is computed the same way whichever thread runs it.
#include <algorithm>
#include <exception>
#include <memory>
#include <numeric>
#include <string_view>
#include <type_traits>
#include <vector>

namespace tablegrasp {

class ThreadPool {
 public:
  // `threads` counts the caller: 1 runs everything on the calling thread, 0 takes every core.
  // Throws InvalidArgument outside [0, kMaxThreads].
  explicit ThreadPool(int threads = 1);
  ~ThreadPool();
  ThreadPool(ThreadPool&&) noexcept;
  ThreadPool& operator=(ThreadPool&&) noexcept;

  static constexpr int kMaxThreads = 256;
  // 0 -> the cores this machine has, else `threads`; InvalidArgument naming `name` outside [0, kMaxThreads].
  static int resolve(int threads, std::string_view name = "threads");
  int size() const { return size_; }

  // Calls task(k) once for every k in [0, count), spread over the threads (the caller takes part),
  // and returns when all are done. The first exception a task throws is rethrown here, after the
  // others have finished.
  template <class Task>
  void run(int count, Task&& task) {
    if (count <= 0) return;
    if (size_ == 1 || count == 1) {
      std::exception_ptr error;
      for (int k = 0; k < count; ++k) {
        try {
          task(k);
        } catch (...) {
          if (!error) error = std::current_exception();
        }
      }
      if (error) std::rethrow_exception(error);
      return;
    }
    using Stored = std::remove_reference_t<Task>;
    run_erased(
        count, [](void* t, int k) { (*static_cast<Stored*>(t))(k); },
        const_cast<void*>(static_cast<const void*>(&task)));
  }

 private:
  struct Shared;
  void run_erased(int count, void (*call)(void*, int), void* task);

  int size_ = 1;
  std::unique_ptr<Shared> shared_;
};

// The rows [begin, end) of band k when `rows` are split into `bands` bands whose starts are
// multiples of `align` (so that a band owns whole cells or normal-grid rows).
struct RowBand {
  int begin = 0, end = 0;
};
inline RowBand row_band(int rows, int bands, int k, int align = 1) {
  const int units = (rows + align - 1) / align;
  const auto start = [&](int b) { return std::min(rows, int((long long)(units)*b / bands) * align); };
  return RowBand{start(k), start(k + 1)};
}

// Calls task(k) for every k in [0, count): on the pool's threads when there is one, else in order.
template <class Task>
void run_tasks(ThreadPool* pool, int count, Task&& task) {
  if (pool) {
    pool->run(count, task);
    return;
  }
  for (int k = 0; k < count; ++k) task(k);
}

// [0, count) into `order` by decreasing size(k), ties by k: tasks handed to the threads in that
// order (the threads take the next as they finish one) end together, the large ones not left last.
template <class Size>
void largest_first(int count, Size&& size, std::vector<int>& order) {
  if (order.capacity() < std::size_t(count)) order.reserve(std::size_t(count) + std::size_t(count) / 4 + 16);
  order.resize(std::size_t(count));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return size(a) != size(b) ? size(a) > size(b) : a < b; });
}

// How many bands a stage splits `items` (rows, points) into on `pool`: one without a pool, and
// at least `min_per_band` items each (fewer are not worth waking a thread for).
inline int band_count(const ThreadPool* pool, int items, int min_per_band = 1) {
  return pool ? std::max(1, std::min(pool->size(), items / min_per_band)) : 1;
}

// Calls body(begin_row, end_row, band) for each of band_count(pool, rows) row bands, on the pool's
// threads when there is one.
template <class Body>
void for_each_row_band(ThreadPool* pool, int rows, Body&& body, int align = 1) {
  const int bands = band_count(pool, rows);
  if (bands == 1) {
    body(0, rows, 0);
    return;
  }
  pool->run(bands, [&](int k) {
    const RowBand band = row_band(rows, bands, k, align);
    body(band.begin, band.end, k);
  });
}

}  // namespace tablegrasp
