#include "planner/parallel.h"

#include <sched.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <fstream>
#include <mutex>
#include <thread>
#include <vector>

namespace fibertwin {
namespace {

// Set on the pool's workers and on a caller while it takes part in a loop: a loop started from
// inside a loop runs serially instead of waiting for the pool it is part of.
thread_local bool in_pool_loop = false;

constexpr int kMaxWorkers = 255;

class Pool {
 public:
  static Pool& instance() {
    static Pool pool;
    return pool;
  }

  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  // False when another thread is using the pool (the caller then runs the loop itself).
  bool try_run(int helpers, long n, long grain, const std::function<void(long, long)>& body) {
    std::unique_lock<std::mutex> use(in_use_, std::try_to_lock);
    if (!use.owns_lock()) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      while (static_cast<int>(workers_.size()) < helpers) {
        const int index = static_cast<int>(workers_.size());
        workers_.emplace_back([this, index] { work(index); });
      }
      body_ = &body;
      n_ = n;
      grain_ = grain;
      next_.store(0, std::memory_order_relaxed);
      error_ = nullptr;
      wanted_.store(helpers);
      active_.store(helpers);
      generation_.fetch_add(1);
    }
    wake_.notify_all();
    in_pool_loop = true;
    run_chunks();
    in_pool_loop = false;
    std::exception_ptr error;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      done_.wait(lock, [this] { return active_.load() == 0; });
      body_ = nullptr;
      error = error_;
    }
    if (error) std::rethrow_exception(error);
    return true;
  }

 private:
  Pool() = default;

  void work(int index) {
    in_pool_loop = true;
    uint64_t seen = 0;
    const auto wanted = [&] { return generation_.load() != seen && index < wanted_.load(); };
    for (;;) {
      // Sleep, never spin, until a loop wants this worker: polling for 50 us with yields before
      // sleeping saved 11 % on a quiet machine and cost 7 times on a busy one (measured,
      // docs/performance.md).
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || wanted(); });
        if (stop_) return;
        seen = generation_.load();
      }
      run_chunks();
      if (active_.fetch_sub(1) == 1) {
        std::lock_guard<std::mutex> lock(mutex_);
        done_.notify_one();
      }
    }
  }

  void run_chunks() {
    for (;;) {
      const long begin = next_.fetch_add(grain_, std::memory_order_relaxed);
      if (begin >= n_) return;
      try {
        (*body_)(begin, std::min(begin + grain_, n_));
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex_);
        if (!error_) error_ = std::current_exception();
        next_.store(n_, std::memory_order_relaxed);
      }
    }
  }

  std::mutex in_use_;  // one loop at a time
  std::mutex mutex_;   // the fields below
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  const std::function<void(long, long)>* body_ = nullptr;
  long n_ = 0, grain_ = 1;
  std::atomic<long> next_{0};
  std::atomic<int> wanted_{0}, active_{0};
  std::atomic<uint64_t> generation_{0};
  bool stop_ = false;
  std::mutex error_mutex_;
  std::exception_ptr error_;
};

}  // namespace

void parallel_chunks(int threads, long n, long grain, const std::function<void(long, long)>& body) {
  if (n <= 0) return;
  grain = std::max(1L, grain);
  const long chunks = (n + grain - 1) / grain;
  const long helpers =
      std::min({static_cast<long>(threads) - 1, chunks - 1, static_cast<long>(kMaxWorkers)});
  if (helpers <= 0 || in_pool_loop ||
      !Pool::instance().try_run(static_cast<int>(helpers), n, grain, body))
    body(0, n);
}

int resolve_threads(int requested) {
  if (requested > 0) return requested;
  cpu_set_t set;
  CPU_ZERO(&set);
  int cores = sched_getaffinity(0, sizeof set, &set) == 0 ? CPU_COUNT(&set) : 0;
  if (cores <= 0) cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  double load = 0;
  std::ifstream("/proc/loadavg") >> load;
  if (!std::isfinite(load) || load < 0) load = 0;
  const long free = std::lround(static_cast<double>(cores) - load);
  return static_cast<int>(std::clamp(free, 1L, static_cast<long>(cores)));
}

}  // namespace fibertwin
