#pragma once
// The worker pool behind every parallel loop of the planner, the checker and `campaign`.
//
// Why not OpenMP: libgomp's workers spin at every barrier, and a step has several; on a machine
// whose cores are busy (CI, a laptop, a shared observatory workstation) a second thread then
// made a plan 15-40 times slower (docs/performance.md, "Threads on a busy machine"). These
// workers sleep between loops, and a loop is cut into chunks taken by whichever thread is free,
// so a worker the system has descheduled holds up one chunk, not a fixed half of the loop.
// Every index is computed by the same code whatever thread takes it: outputs written per index
// are identical for any thread count.

#include <functional>

namespace fibertwin {

/// Runs `body(begin, end)` over [0, n) in chunks of at most `grain` indices, on up to `threads`
/// threads, the caller being one of them. Serial when `threads` <= 1, when there is a single
/// chunk, when called from inside a loop of the pool, or while another thread is using it. The
/// first exception thrown by `body` is rethrown in the caller after every chunk has ended.
void parallel_chunks(int threads, long n, long grain, const std::function<void(long, long)>& body);

/// `body(i)` for every i in [0, n), as `parallel_chunks`.
template <class Body>
void parallel_for(int threads, long n, long grain, const Body& body) {
  parallel_chunks(threads, n, grain, [&body](long begin, long end) {
    for (long i = begin; i < end; ++i) body(i);
  });
}

/// The thread count for a `--threads` value: `requested` when positive; for 0, the cores that
/// are free now (the cores less the one-minute load average, rounded, at least 1).
int resolve_threads(int requested);

}  // namespace fibertwin
