#include "planner/internal/pair_search.h"

#include <algorithm>
#include <cstdint>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "models/envelope.h"
#include "planner/internal/guard.h"

namespace fibertwin {

namespace {

// Cells of the lattice one move spans: moves of 4° instead of 2° found all four pairs of the
// guarded MOONS field in 0.02-0.6 million pairs of cells, where 2° found two in 3 million (6°
// found one).
constexpr int kStride = 2;

// Is the move of `mover` from `from` (its frame `fm`) to `to` clear of `other` held at `at` (its
// frame `fo`) by the guard's rule?
bool pair_move_clear(const Problem& p, size_t mover, const JointPose& from, const ArmFrame& fm,
                     const JointPose& to, size_t other, const JointPose& at, const ArmFrame& fo) {
  const Scene& s = *p.scene;
  return pair_step_clear(p, Motion{&s.arms[mover], from, to}, fm, Motion{&s.arms[other], at, at},
                         fo);
}

// One of the two: its lattice around where it starts, the step checks against everyone but the
// other (memoised per cell and direction), and its goal.
struct Side {
  Side(const Problem& p, size_t who, size_t other, const std::vector<JointPose>& poses,
       const JointPose& to)
      : arm(p.scene->arms[who]),
        grid(p, who),
        search(p, who, poses, soft(p, other)),
        goal(JointGrid::units(to)) {}
  static std::vector<uint8_t> soft(const Problem& p, size_t other) {
    std::vector<uint8_t> s(p.size(), 0);
    s[other] = 1;
    return s;
  }
  const Arm& arm;
  JointGrid grid;
  LatticeSearch search;
  JointGrid::Units goal;
  std::optional<JointGrid::Window> win;
  std::vector<int8_t> step_ok;                  // [cell * 9 + direction]: -1 not yet asked
  std::vector<std::optional<ArmFrame>> frames;  // per cell, once asked

  // The cell one step in `dir` (0-8, 4 the cell itself) from `cell`, if its step is clear.
  long step(long cell, int dir) {
    const long r = cell / win->count[1] + dir / 3 - 1, c = cell % win->count[1] + dir % 3 - 1;
    if (r < 0 || r >= win->count[0] || c < 0 || c >= win->count[1]) return -1;
    const long to = r * win->count[1] + c;
    int8_t& ok = step_ok[static_cast<size_t>(cell * 9 + dir)];
    if (ok < 0) ok = search.clear(pose(cell), pose(to));
    return ok ? to : -1;
  }
  JointPose pose(long cell) const { return JointGrid::pose(win->at(cell, grid)); }
  const ArmFrame& frame(long cell) {
    std::optional<ArmFrame>& f = frames[static_cast<size_t>(cell)];
    if (!f) f = arm_frame(arm, pose(cell));
    return *f;
  }
  long to_goal(long cell) const { return grid.steps(win->at(cell, grid), goal); }
  bool near_goal(long cell) const { return grid.near(win->at(cell, grid), goal); }
};

// A pose of each of the two, in grid units.
struct Waypoint {
  JointGrid::Units a, b;
};

// The straight move of both from `from` to `to`, at full speed on the slowest joint, its poses
// after the first appended to `pa` and `pb`.
void along_both(const JointGrid& ga, const JointGrid& gb, const Waypoint& from, const Waypoint& to,
                StepPath& pa, StepPath& pb) {
  const long steps = std::max(ga.steps(from.a, to.a), gb.steps(from.b, to.b));
  for (long k = 1; k <= steps; ++k) {
    pa.push_back(JointGrid::along(from.a, to.a, k, steps));
    pb.push_back(JointGrid::along(from.b, to.b, k, steps));
  }
}

// Waypoints the search found (one of the two moving between each, the other holding) joined by
// straight moves of both at once where every step of those is clear, the farthest first, looking
// at most kLookAhead ahead: the search's moves one at a time took about twice the time.
constexpr size_t kLookAhead = 24;
std::vector<Waypoint> shortcut(const Problem& p, size_t a, size_t b, const Side& sa, const Side& sb,
                               const std::vector<Waypoint>& way) {
  const Scene& s = *p.scene;
  const auto clear = [&](const Waypoint& from, const Waypoint& to) {
    StepPath pa{JointGrid::pose(from.a)}, pb{JointGrid::pose(from.b)};
    along_both(sa.grid, sb.grid, from, to, pa, pb);
    for (size_t k = 0; k + 1 < pa.size(); ++k) {
      if (!sa.search.clear(pa[k], pa[k + 1]) || !sb.search.clear(pb[k], pb[k + 1])) return false;
      const Motion ma{&s.arms[a], pa[k], pa[k + 1]}, mb{&s.arms[b], pb[k], pb[k + 1]};
      if (!pair_step_clear(p, ma, arm_frame(s.arms[a], pa[k]), mb, arm_frame(s.arms[b], pb[k])))
        return false;
    }
    return true;
  };
  std::vector<Waypoint> out;
  for (size_t at = 0; at + 1 < way.size();) {
    size_t next = at + 1;
    for (size_t far = std::min(way.size() - 1, at + kLookAhead); far > at + 1; --far)
      if (clear(way[at], way[far])) {
        next = far;
        break;
      }
    out.push_back(way[next]);
    at = next;
  }
  return out;
}

}  // namespace

std::optional<std::pair<StepPath, StepPath>> pair_path(const Problem& p, size_t a, size_t b,
                                                       const std::vector<JointPose>& poses,
                                                       const JointPose& goal_a,
                                                       const JointPose& goal_b, long max_nodes,
                                                       long* spent, long greed) {
  if (spent) *spent = 0;
  Side sa(p, a, b, poses, goal_a), sb(p, b, a, poses, goal_b);
  sa.win = sa.grid.window(JointGrid::units(poses[a]));
  sb.win = sb.grid.window(JointGrid::units(poses[b]));
  if (!sa.win || !sb.win) return std::nullopt;
  sa.step_ok.assign(static_cast<size_t>(sa.win->cells() * 9), -1);
  sb.step_ok.assign(static_cast<size_t>(sb.win->cells() * 9), -1);
  sa.frames.resize(static_cast<size_t>(sa.win->cells()));
  sb.frames.resize(static_cast<size_t>(sb.win->cells()));
  const long nb = sb.win->cells();
  struct Node {
    long ca, cb, g, parent;
  };
  std::vector<Node> nodes;
  std::unordered_map<long, long> best;         // ca * nb + cb -> the least g pushed
  using Entry = std::tuple<long, long, long>;  // (estimate, left, node)
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const auto push = [&](long ca, long cb, long g, long parent) {
    const long key = ca * nb + cb;
    if (auto it = best.find(key); it != best.end() && it->second <= g) return;
    best[key] = g;
    nodes.push_back({ca, cb, g, parent});
    const long h = sa.to_goal(ca) + sb.to_goal(cb);
    open.emplace(g + greed * h, h, static_cast<long>(nodes.size()) - 1);
  };
  push(sa.win->home(), sb.win->home(), 0, -1);
  long expanded = 0;
  while (!open.empty()) {
    const long idx = std::get<2>(open.top());
    open.pop();
    const Node node = nodes[static_cast<size_t>(idx)];
    if (best[node.ca * nb + node.cb] < node.g) continue;
    if (++expanded > max_nodes) break;
    if (spent) *spent = expanded;
    const JointPose qa = sa.pose(node.ca), qb = sb.pose(node.cb);
    if (sa.near_goal(node.ca) && sb.near_goal(node.cb) && sa.search.clear(qa, goal_a) &&
        pair_move_clear(p, a, qa, sa.frame(node.ca), goal_a, b, qb, sb.frame(node.cb)) &&
        sb.search.clear(qb, goal_b) &&
        pair_move_clear(p, b, qb, sb.frame(node.cb), goal_b, a, goal_a,
                        arm_frame(sa.arm, goal_a))) {
      std::vector<Waypoint> way;
      for (long x = idx; x >= 0; x = nodes[static_cast<size_t>(x)].parent)
        way.push_back({sa.win->at(nodes[static_cast<size_t>(x)].ca, sa.grid),
                       sb.win->at(nodes[static_cast<size_t>(x)].cb, sb.grid)});
      std::reverse(way.begin(), way.end());
      way.push_back({JointGrid::units(goal_a), way.back().b});
      way.push_back({JointGrid::units(goal_a), JointGrid::units(goal_b)});
      StepPath pa{poses[a]}, pb{poses[b]};
      for (const Waypoint& w : shortcut(p, a, b, sa, sb, way)) {
        // The segment from the last waypoint to w, both at once.
        const Waypoint from{JointGrid::units(pa.back()), JointGrid::units(pb.back())};
        along_both(sa.grid, sb.grid, from, w, pa, pb);
      }
      pa.back() = goal_a;
      pb.back() = goal_b;
      return std::make_pair(std::move(pa), std::move(pb));
    }
    // One of the two moves a cell, the other holds.
    for (int dir = 0; dir < 9; ++dir) {
      if (dir == 4) continue;
      long ta = node.ca, tb = node.cb;
      for (int r = 0; r < kStride && ta >= 0; ++r) ta = sa.step(ta, dir);
      for (int r = 0; r < kStride && tb >= 0; ++r) tb = sb.step(tb, dir);
      if (const long to = ta; to >= 0 && pair_move_clear(p, a, qa, sa.frame(node.ca), sa.pose(to),
                                                         b, qb, sb.frame(node.cb)))
        push(to, node.cb,
             node.g + sa.grid.steps(sa.win->at(node.ca, sa.grid), sa.win->at(to, sa.grid)), idx);
      if (const long to = tb; to >= 0 && pair_move_clear(p, b, qb, sb.frame(node.cb), sb.pose(to),
                                                         a, qa, sa.frame(node.ca)))
        push(node.ca, to,
             node.g + sb.grid.steps(sb.win->at(node.cb, sb.grid), sb.win->at(to, sb.grid)), idx);
    }
  }
  return std::nullopt;
}

}  // namespace fibertwin
