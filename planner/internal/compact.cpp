#include "planner/internal/compact.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "planner/internal/timed_search.h"

namespace fibertwin {

namespace {

// Positioners planned again for one shift: beyond this many the shift is not tried.
constexpr size_t kMaxEarly = 40;
// States one of their timed searches may expand.
constexpr int kMaxNodes = 20000;
// Rungs of the ladder tried.
constexpr int kMaxRungs = 8;
// States all of compaction's searches may expand, per positioner of the field: the cost stays
// O(N) however many shifts fail.
constexpr long kBudgetPerPositioner = 600;

// `i`'s move to `stop` in `tr` with `shift` samples of its longest wait left out: what comes
// after the wait keeps its timing relative to everyone shifted by `shift`, what comes before it
// keeps its own. Empty when no wait is that long. (Taking the samples from the earliest or the
// latest waits instead changed 2 of 100 fields, one for the worse: docs/performance.md.)
StepPath without_wait(const Trajectory& tr, size_t i, long stop, long shift) {
  long begin = 0, length = 0;
  for (long k = 0; k <= stop;) {
    long e = k;
    while (e < stop && tr.pose(static_cast<size_t>(e + 1), i) == tr.pose(static_cast<size_t>(k), i))
      ++e;
    if (e - k > length) begin = k, length = e - k;
    k = e + 1;
  }
  if (length < shift) return {};
  StepPath path;
  for (long k = 0; k <= stop; ++k)
    if (k <= begin || k > begin + shift) path.push_back(tr.pose(static_cast<size_t>(k), i));
  return path;
}

}  // namespace

long compact(const Problem& p, Trajectory& tr) {
  const size_t n = p.size();
  const long last = static_cast<long>(tr.samples()) - 1;
  if (last <= 0 || n == 0) return 0;
  const double dt = tr.times[1] - tr.times[0];
  const std::vector<long> first = move_starts(tr), stops = move_ends(tr);
  const long bound = static_cast<long>(std::ceil(p.lower_bound_s / dt - 1e-9));
  int rungs = 0;
  long budget = kBudgetPerPositioner * static_cast<long>(n);
  for (int tenth = 10;; ++tenth) {
    const long end = (bound * tenth + 9) / 10;
    if (end >= last) break;
    const long shift = last - end;
    std::vector<size_t> early;
    for (size_t i = 0; i < n; ++i)
      if (first[i] < shift) early.push_back(i);
    if (early.size() > kMaxEarly) continue;
    if (++rungs > kMaxRungs) break;
    // The longest moves first: the hardest to fit, so a shift that fails fails soon.
    std::sort(early.begin(), early.end(), [&](size_t a, size_t b) {
      return first[a] != first[b] ? first[a] < first[b] : a < b;
    });
    Trajectory out;
    out.positioners = n;
    std::vector<uint8_t> again(n, 0);
    for (size_t i : early) again[i] = 1;
    for (long k = 0; k <= end; ++k) {
      out.times.push_back(static_cast<double>(k) * dt);
      for (size_t i = 0; i < n; ++i) {
        // Those planned again hold their start until their turn.
        const JointPose q = tr.pose(again[i] ? 0 : static_cast<size_t>(k + shift), i);
        out.alpha.push_back(q.alpha);
        out.beta.push_back(q.beta);
      }
    }
    bool all = true;
    for (size_t i : early) {
      const TimedSearch search(p, i, out);
      // As it moved before, if that still keeps clear of the others and ends in time; else a
      // timed path of its own.
      std::optional<StepPath> path;
      const long stop = stops[i];
      if (stop <= end) {
        StepPath before;
        for (long k = 0; k <= stop; ++k) before.push_back(tr.pose(static_cast<size_t>(k), i));
        if (search.follows(before, 0)) path = std::move(before);
      }
      // Or as it moved before with a wait of its own shortened (a turn at the fold first, then
      // the way back's move from its time): the later part as timed as everyone else's.
      if (!path) {
        StepPath shorter = without_wait(tr, i, stop, shift);
        if (!shorter.empty() && static_cast<long>(shorter.size()) <= end + 1 &&
            search.follows(shorter, 0))
          path = std::move(shorter);
      }
      if (!path && budget > 0) {
        int spent = 0;
        path = search.path(tr.pose(0, i), 0, tr.pose(static_cast<size_t>(last), i), end,
                           static_cast<int>(std::min<long>(kMaxNodes, budget)), &spent);
        budget -= spent;
      }
      if (!path) {
        all = false;
        break;
      }
      for (long k = 0; k <= end; ++k) {
        const JointPose& q = (*path)[std::min(static_cast<size_t>(k), path->size() - 1)];
        out.alpha[static_cast<size_t>(k) * n + i] = q.alpha;
        out.beta[static_cast<size_t>(k) * n + i] = q.beta;
      }
    }
    if (!all) continue;
    tr = std::move(out);
    return shift;
  }
  return 0;
}

}  // namespace fibertwin
