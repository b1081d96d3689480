// The worker pool: every index once, whatever the threads, the grain or a concurrent caller;
// exceptions reach the caller; a loop inside a loop runs serially instead of deadlocking.

#include "planner/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace fibertwin {
namespace {

std::vector<int> visits(int threads, long n, long grain) {
  std::vector<int> count(static_cast<size_t>(n), 0);
  parallel_for(threads, n, grain, [&](long i) { ++count[static_cast<size_t>(i)]; });
  return count;
}

TEST(Parallel, EveryIndexOnceForAnyThreadsAndGrain) {
  for (int threads : {1, 2, 3, 8})
    for (long n : {0L, 1L, 7L, 1000L, 4097L})
      for (long grain : {1L, 16L, 5000L}) {
        const std::vector<int> count = visits(threads, n, grain);
        for (long i = 0; i < n; ++i)
          ASSERT_EQ(count[static_cast<size_t>(i)], 1)
              << "index " << i << " of " << n << ", threads " << threads << ", grain " << grain;
      }
}

TEST(Parallel, ChunksCoverTheRangeWithoutOverlap) {
  std::vector<std::atomic<int>> seen(1000);
  std::atomic<int> chunks{0};
  parallel_chunks(4, 1000, 64, [&](long begin, long end) {
    EXPECT_LE(end - begin, 64);
    EXPECT_LT(begin, end);
    for (long i = begin; i < end; ++i) seen[static_cast<size_t>(i)]++;
    ++chunks;
  });
  for (auto& s : seen) EXPECT_EQ(s.load(), 1);
  EXPECT_EQ(chunks.load(), 16);  // ceil(1000 / 64)
}

TEST(Parallel, TheFirstExceptionReachesTheCallerAndThePoolStillWorks) {
  EXPECT_THROW(parallel_for(2, 1000, 10,
                            [](long i) {
                              if (i == 537) throw std::runtime_error("index 537");
                            }),
               std::runtime_error);
  EXPECT_EQ(visits(2, 1000, 10), std::vector<int>(1000, 1));
}

TEST(Parallel, ALoopInsideALoopRunsSerially) {
  std::vector<std::atomic<int>> seen(100 * 50);
  parallel_for(2, 100, 1, [&](long i) {
    parallel_for(2, 50, 1, [&](long j) { seen[static_cast<size_t>(i * 50 + j)]++; });
  });
  for (auto& s : seen) EXPECT_EQ(s.load(), 1);
}

TEST(Parallel, TwoCallersAtOnceBothGetEveryIndex) {
  std::vector<int> a, b;
  std::thread other([&] {
    for (int k = 0; k < 200; ++k) a = visits(2, 3000, 7);
  });
  for (int k = 0; k < 200; ++k) b = visits(2, 3000, 7);
  other.join();
  EXPECT_EQ(a, std::vector<int>(3000, 1));
  EXPECT_EQ(b, std::vector<int>(3000, 1));
}

TEST(Parallel, ZeroThreadsResolveToTheFreeCores) {
  EXPECT_EQ(resolve_threads(3), 3);
  const int free = resolve_threads(0);
  EXPECT_GE(free, 1);
  EXPECT_LE(free, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
}

}  // namespace
}  // namespace fibertwin
