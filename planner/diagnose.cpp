#include "planner/diagnose.h"

#include <algorithm>
#include <map>

#include "models/envelope.h"
#include "planner/internal/guard.h"
#include "planner/internal/make_way.h"
#include "planner/planner.h"

namespace fibertwin {

std::vector<Deadlock> diagnose_deadlocks(const Problem& p, const Trajectory& t,
                                         const std::vector<JointPose>& goals) {
  const Scene& s = *p.scene;
  const size_t n = p.size(), last = t.samples() - 1;
  std::vector<JointPose> end(n);
  for (size_t i = 0; i < n; ++i) end[i] = t.pose(last, i);
  std::vector<uint8_t> short_of(n, 0);
  for (size_t i = 0; i < n; ++i) short_of[i] = p.targeted(i) && !fiber_on_target(s, i, end[i]);
  auto neighbour = [&](int k, size_t i) { return p.other(k, i); };
  // The wait-for graph: i waits for the neighbours within a millimetre of where it would be
  // half a second further on its way.
  std::vector<std::vector<size_t>> waits(n);
  for (size_t i = 0; i < n; ++i) {
    if (!short_of[i]) continue;
    const JointPose ahead = pose_ahead(p, i, end[i], goals[i], 0.5);
    std::vector<std::pair<double, size_t>> near;
    for (int k : p.pairs_of[i]) {
      const size_t j = neighbour(k, i);
      const double c = pose_clearance(s, i, ahead, j, end[j]);
      if (c < 1.0) near.emplace_back(c, j);
    }
    std::sort(near.begin(), near.end());
    for (const auto& [c, j] : near) waits[i].push_back(j);
  }
  std::vector<Deadlock> out;
  for (size_t i = 0; i < n; ++i) {
    if (!short_of[i]) continue;
    Deadlock d;
    d.index = i;
    for (size_t j : waits[i]) d.blockers.push_back(s.layout.positioners[j].id);
    // When it last came closer to its goal (by a tenth of a step or more).
    double best = 1e300;
    for (size_t k = 0; k <= last; ++k) {
      const double to_go = move_time(s.arms[i], t.pose(k, i), goals[i]);
      if (to_go < best - 0.1 * p.params.dt_s) best = to_go, d.since_s = t.times[k];
    }
    bool occupied = false;
    for (int k : p.pairs_of[i]) {
      const size_t j = neighbour(k, i);
      if (pose_clearance(s, i, goals[i], j, end[j]) < p.params.guard_clearance_mm) {
        occupied = true;
        if (std::find(waits[i].begin(), waits[i].end(), j) == waits[i].end())
          d.blockers.push_back(s.layout.positioners[j].id);
      }
    }
    auto waits_for = [&](size_t a, size_t b) {
      return std::find(waits[a].begin(), waits[a].end(), b) != waits[a].end();
    };
    if (d.since_s >= t.times[last] - 2 * p.params.dt_s && last > 0) {
      d.kind = "out of time";
    } else if (occupied) {
      d.kind = "target occupied";
    } else if (waits[i].empty()) {
      d.kind = "zones";
    } else {
      d.kind = "";
      for (size_t j : waits[i])
        if (short_of[j] && waits_for(j, i)) d.kind = "head-on pair";
      if (d.kind.empty()) {
        // Follow the first short blocker: back to i is a cycle, on to others a chain.
        size_t at = i;
        std::vector<size_t> path{i};
        for (int hops = 0; hops < 32; ++hops) {
          size_t next = n;
          for (size_t j : waits[at])
            if (short_of[j]) {
              next = j;
              break;
            }
          if (next == n) break;
          if (next == i) {
            d.kind = "cycle";
            break;
          }
          if (std::find(path.begin(), path.end(), next) != path.end()) break;
          path.push_back(next);
          at = next;
        }
        if (d.kind.empty() && path.size() > 1) d.kind = "chain";
      }
      if (d.kind.empty()) {
        const size_t j = waits[i].front();
        d.kind = p.kind[j] == GoalKind::kTarget ? "converged neighbour in the way" : "obstacle";
      }
    }
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace fibertwin
