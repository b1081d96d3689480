#include "planner/internal/leg_groups.h"

#include <algorithm>

namespace fibertwin {

long group_start(const std::vector<long>& ends, const std::vector<std::vector<size_t>>& near,
                 const std::vector<size_t>& group) {
  long at = 0;
  for (size_t i : group) {
    // One held segment first: the rule on speed change then holds across the join, as it does
    // from rest at the start of every leg, and a reversal passes through a stop.
    at = std::max(at, ends[i] + 1);
    for (size_t j : near[i]) at = std::max(at, ends[j]);
  }
  return at;
}

Trajectory join_groups(const Trajectory& tr, const Trajectory& next,
                       const std::vector<std::vector<size_t>>& near, long segments,
                       double segment_s, std::vector<uint8_t>& placed) {
  const size_t n = tr.positioners;
  const std::vector<long> ends = move_ends(tr), moves = move_ends(next);
  std::vector<long> at(n, -1);
  placed.assign(n, 0);
  std::vector<uint8_t> seen(n, 0);
  long length = static_cast<long>(tr.samples()) - 1;
  for (size_t root = 0; root < n; ++root) {
    if (seen[root] || moves[root] == 0) continue;
    std::vector<size_t> group{root};
    seen[root] = 1;
    for (size_t g = 0; g < group.size(); ++g)
      for (size_t j : near[group[g]])
        if (!seen[j] && moves[j] > 0) seen[j] = 1, group.push_back(j);
    const long start = group_start(ends, near, group);
    long end = start;
    for (size_t i : group) end = std::max(end, start + moves[i]);
    if (end > segments) continue;
    for (size_t i : group) at[i] = start, placed[i] = 1;
    length = std::max(length, end);
  }
  Trajectory out;
  out.positioners = n;
  const long last_tr = static_cast<long>(tr.samples()) - 1,
             last_next = static_cast<long>(next.samples()) - 1;
  for (long k = 0; k <= length; ++k) {
    out.times.push_back(static_cast<double>(k) * segment_s);
    for (size_t i = 0; i < n; ++i) {
      const JointPose q = at[i] >= 0 && k >= at[i] ? next.pose(std::min(k - at[i], last_next), i)
                                                   : tr.pose(std::min(k, last_tr), i);
      out.alpha.push_back(q.alpha);
      out.beta.push_back(q.beta);
    }
  }
  end_with_last_move(out);
  return out;
}

}  // namespace fibertwin
