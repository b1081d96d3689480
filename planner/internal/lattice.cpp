#include "planner/internal/lattice.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <queue>
#include <tuple>

#include "models/envelope.h"
#include "models/units.h"

namespace fibertwin {

namespace {

// Cells of about this size per joint: fine enough to pass between two arms at the pitches of
// MOONS and SDSS-V, coarse enough that a search of a whole joint space stays in milliseconds.
constexpr double kCellDeg = 2.0;
// What a step through a soft obstacle costs, in steps: a neighbour stepping aside costs it two
// moves, so a detour of up to about a second is preferred.
constexpr long kSoftPenalty = 10;

long ceil_div(long x, long d) {
  return (x + d - 1) / d;
}
long floor_div(long x, long d) {
  return x >= 0 ? x / d : -ceil_div(-x, d);
}

long to_units(double radians) {
  return std::lround(radians * kDegPerRad * 1e6);
}
double from_units(long units) {
  return static_cast<double>(units) / 1e6 * kRadPerDeg;
}

}  // namespace

JointGrid::JointGrid(const Problem& problem, size_t mover) {
  const Arm& arm = problem.scene->arms[mover];
  const double dt = problem.params.dt_s;
  const double speed[2] = {arm.alpha.max_speed, arm.beta.max_speed};
  const JointLimits* limit[2] = {&arm.alpha, &arm.beta};
  const long c = std::lround(kCellDeg * 1e6);
  for (int q = 0; q < 2; ++q) {
    // A step a hair under full speed: rounding never takes it over the limit.
    step[q] = std::max(1L, static_cast<long>(std::floor(speed[q] * dt * kDegPerRad * 1e6)) - 1);
    const long n = std::max(1L, std::lround(static_cast<double>(c) / static_cast<double>(step[q])));
    cell[q] = step[q] < c ? n * step[q] : c;
    // Rounded as a pose is (to_units): a unit standing on its stop, as one folded at its datum
    // does, is then on the lattice too (floor and ceil left SDSS-V's per-unit stops, off the
    // grid, one unit short of the pose on them, and such a unit could not step aside at all).
    // The grid's half unit past a stop is within what check allows.
    lo[q] = to_units(limit[q]->min);
    hi[q] = to_units(limit[q]->max);
  }
}

JointGrid::Units JointGrid::units(const JointPose& q) {
  return {to_units(q.alpha), to_units(q.beta)};
}

JointPose JointGrid::pose(Units u) {
  return {from_units(u.a), from_units(u.b)};
}

long JointGrid::steps(Units a, Units b) const {
  return std::max(ceil_div(std::abs(b.a - a.a), step[0]), ceil_div(std::abs(b.b - a.b), step[1]));
}

JointPose JointGrid::along(Units a, Units b, long k, long steps) {
  const double f = static_cast<double>(k) / static_cast<double>(steps);
  return pose({a.a + std::lround(f * static_cast<double>(b.a - a.a)),
               a.b + std::lround(f * static_cast<double>(b.b - a.b))});
}

std::optional<JointGrid::Window> JointGrid::window(Units origin) const {
  Window w{origin, {}, {}};
  const long at[2] = {origin.a, origin.b};
  for (int q = 0; q < 2; ++q) {
    if (at[q] < lo[q] || at[q] > hi[q]) return std::nullopt;
    w.first[q] = -floor_div(at[q] - lo[q], cell[q]);
    w.count[q] = floor_div(hi[q] - at[q], cell[q]) - w.first[q] + 1;
  }
  return w;
}

bool motion_clear(const Motion& m, const Capsule& fixed, const JointPose& fixed_pose,
                  const Arm& fixed_arm, const EnvelopeLayer& layer, double threshold) {
  const double now = capsule_clearance(layer_capsule(*m.arm, layer, m.from), fixed);
  if (now < threshold) return false;
  // Quick proof first, as the guard does: the clearance now less how far the capsule can move.
  if (now - sweep_bound(*m.arm, layer, m.to.alpha - m.from.alpha, m.to.beta - m.from.beta) >=
      threshold)
    return true;
  return swept_clear(m, Motion{&fixed_arm, fixed_pose, fixed_pose}, layer, threshold);
}

LatticeSearch::LatticeSearch(const Problem& problem, size_t mover,
                             const std::vector<JointPose>& poses, const std::vector<uint8_t>& soft)
    : problem_(problem), mover_(mover), grid_(problem, mover) {
  const Scene& s = *problem.scene;
  from_.resize(s.model.layers.size());
  sweep_.resize(s.model.layers.size());
  for (int k : problem.pairs_of[mover]) {
    const size_t other = problem.other(k, mover);
    const bool is_soft = !soft.empty() && soft[other];
    Obstacle o{other, poses[other], is_soft, {}};
    // One the mover cannot reach in any pose, as it stands, is no obstacle.
    const Arm& arm = s.arms[mover];
    bool within = false;
    for (const EnvelopeLayer& layer : s.model.layers) {
      const Capsule c = layer_capsule(s.arms[other], layer, poses[other]);
      o.capsules.push_back(c);
      const double reach =
          arm.l1 + std::max(std::abs(layer.s0_mm), std::abs(layer.s1_mm)) + layer.radius_mm;
      within |= segment_distance(arm.base, arm.base, c.a, c.b) - c.radius - reach <
                problem.params.guard_clearance_mm + 1e-6;
    }
    if (!within) continue;
    any_soft_ |= is_soft;
    obstacles_.push_back(std::move(o));
  }
}

void LatticeSearch::shape(const JointPose& a, const JointPose& b) const {
  const Scene& s = *problem_.scene;
  const Arm& arm = s.arms[mover_];
  const ArmFrame f = arm_frame(arm, a);
  for (size_t l = 0; l < s.model.layers.size(); ++l) {
    from_[l] = frame_capsule(f, s.model.layers[l]);
    sweep_[l] = sweep_bound(arm, s.model.layers[l], b.alpha - a.alpha, b.beta - a.beta);
  }
}

bool LatticeSearch::clear_of(const Obstacle& o, const JointPose& a, const JointPose& b) const {
  const Scene& s = *problem_.scene;
  const double threshold = problem_.params.guard_clearance_mm;
  for (size_t l = 0; l < s.model.layers.size(); ++l) {
    const double now = capsule_clearance(from_[l], o.capsules[l]);
    if (now < threshold) return false;
    // Quick proof first, as the guard does: the clearance now less how far the arm can move.
    if (now - sweep_[l] >= threshold) continue;
    if (!swept_clear(Motion{&s.arms[mover_], a, b}, Motion{&s.arms[o.index], o.pose, o.pose},
                     s.model.layers[l], threshold))
      return false;
  }
  return true;
}

bool LatticeSearch::clear(const JointPose& a, const JointPose& b) const {
  if (!keep_out_clear(problem_.scene->arms[mover_], a, b)) return false;
  shape(a, b);
  for (const Obstacle& o : obstacles_)
    if (!o.soft && !clear_of(o, a, b)) return false;
  return true;
}

int LatticeSearch::conflicts(const JointPose& a, const JointPose& b) const {
  shape(a, b);
  int c = 0;
  for (const Obstacle& o : obstacles_) c += o.soft && !clear_of(o, a, b);
  return c;
}

std::vector<size_t> LatticeSearch::touched(const StepPath& path) const {
  std::vector<size_t> out;
  for (size_t k = 0; k < path.size(); ++k)
    for (const Obstacle& o : obstacles_)
      if (o.soft && std::find(out.begin(), out.end(), o.index) == out.end()) {
        shape(path[k], path[std::min(k + 1, path.size() - 1)]);
        if (!clear_of(o, path[k], path[std::min(k + 1, path.size() - 1)])) out.push_back(o.index);
      }
  return out;
}

bool LatticeSearch::segment(Units a, Units b, StepPath& out) const {
  const long steps = grid_.steps(a, b);
  JointPose prev = JointGrid::pose(a);
  for (long k = 1; k <= steps; ++k) {
    const JointPose next = JointGrid::along(a, b, k, steps);
    if (!clear(prev, next)) return false;
    out.push_back(next);
    prev = next;
  }
  return true;
}

template <class Done>
std::optional<StepPath> LatticeSearch::search(const JointPose& from, const JointPose* to, Done done,
                                              int max_nodes) const {
  const Units start = JointGrid::units(from);
  const std::optional<JointGrid::Window> win = grid_.window(start);
  if (!win) return std::nullopt;
  const long cells = win->cells();
  const long* count = win->count;
  auto units_of = [&](long c) { return win->at(c, grid_); };
  const Units goal = to ? JointGrid::units(*to) : start;
  auto estimate = [&](Units u) -> long { return to ? grid_.steps(u, goal) : 0; };
  std::vector<long> cost(cells, LONG_MAX);
  std::vector<long> parent(cells, -1);
  std::vector<uint8_t> closed(cells, 0);
  using Entry = std::tuple<long, long, long>;  // (estimated total, cost, cell): ties by cell
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  const long origin = win->home();
  cost[origin] = 0;
  open.emplace(estimate(start), 0, origin);
  int expanded = 0;
  StepPath scratch;
  while (!open.empty()) {
    const auto [f, g, c] = open.top();
    open.pop();
    if (closed[c]) continue;
    closed[c] = 1;
    if (++expanded > max_nodes) return std::nullopt;
    const Units here = units_of(c);
    if (std::optional<StepPath> tail = done(here)) {
      std::vector<long> chain;
      for (long x = c; x >= 0; x = parent[x]) chain.push_back(x);
      std::reverse(chain.begin(), chain.end());
      StepPath out{from};
      for (size_t k = 1; k < chain.size(); ++k)
        segment(units_of(chain[k - 1]), units_of(chain[k]), out);
      out.insert(out.end(), tail->begin(), tail->end());
      return out;
    }
    const long row = c / count[1], col = c % count[1];
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if (!dr && !dc) continue;
        const long r2 = row + dr, c2 = col + dc;
        if (r2 < 0 || r2 >= count[0] || c2 < 0 || c2 >= count[1]) continue;
        const long n = r2 * count[1] + c2;
        if (closed[n]) continue;
        const Units there = units_of(n);
        const long steps = grid_.steps(here, there);
        if (g + steps >= cost[n]) continue;
        scratch.clear();
        if (!segment(here, there, scratch)) continue;
        long through = g + steps;
        if (any_soft_) {
          JointPose prev = JointGrid::pose(here);
          for (const JointPose& q : scratch) {
            through += kSoftPenalty * conflicts(prev, q);
            prev = q;
          }
          if (through >= cost[n]) continue;
        }
        cost[n] = through;
        parent[n] = c;
        open.emplace(through + estimate(there), through, n);
      }
  }
  return std::nullopt;
}

std::optional<StepPath> LatticeSearch::path(const JointPose& from, const JointPose& to,
                                            int max_nodes) const {
  const Units goal = JointGrid::units(to);
  auto done = [&](Units u) -> std::optional<StepPath> {
    if (!grid_.near(u, goal)) return std::nullopt;
    StepPath tail;
    if (!segment(u, goal, tail)) return std::nullopt;
    return tail;
  };
  return search(from, &to, done, max_nodes);
}

std::optional<StepPath> LatticeSearch::park(
    const JointPose& from, size_t other, const StepPath& path, int max_nodes,
    const std::function<bool(const JointPose&)>& accept) const {
  const Scene& s = *problem_.scene;
  const double threshold = problem_.params.guard_clearance_mm;
  auto done = [&](Units u) -> std::optional<StepPath> {
    const JointPose here = JointGrid::pose(u);
    for (size_t l = 0; l < s.model.layers.size(); ++l) {
      const EnvelopeLayer& layer = s.model.layers[l];
      const Capsule mine = layer_capsule(s.arms[mover_], layer, here);
      for (size_t k = 0; k < path.size(); ++k) {
        const Motion theirs{&s.arms[other], path[k], path[std::min(k + 1, path.size() - 1)]};
        if (!motion_clear(theirs, mine, here, s.arms[mover_], layer, threshold))
          return std::nullopt;
      }
    }
    if (accept && !accept(here)) return std::nullopt;
    return StepPath{};
  };
  return search(from, nullptr, done, max_nodes);
}

}  // namespace fibertwin
