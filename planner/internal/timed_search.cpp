#include "planner/internal/timed_search.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "models/envelope.h"
#include "planner/internal/guard.h"

namespace fibertwin {

namespace {

// Departure times tried for one move out of one safe interval: a move blocked longer than this
// while both its ends are safe is left to another way round.
constexpr long kMaxDepartures = 100000;
// What the proofs by a capsule's sweep leave to a direct look where rounding could decide (mm).
constexpr double kSlack = 1e-9;

// A disc holding the capsule of `layer` at every one of `frames`, grown by the largest step of
// `swept` (its prefix sums of sweep bounds); infinite without frames.
std::pair<Vec2, double> hull(const std::vector<ArmFrame>& frames, const EnvelopeLayer& layer,
                             const std::vector<double>& swept) {
  if (frames.empty()) return {Vec2::Zero(), std::numeric_limits<double>::infinity()};
  Vec2 lo = frame_capsule(frames[0], layer).a, hi = lo;
  for (const ArmFrame& f : frames) {
    const Capsule c = frame_capsule(f, layer);
    lo = lo.cwiseMin(c.a).cwiseMin(c.b);
    hi = hi.cwiseMax(c.a).cwiseMax(c.b);
  }
  const Vec2 centre = 0.5 * (lo + hi);
  double radius = 0, step = 0;
  for (const ArmFrame& f : frames) {
    const Capsule c = frame_capsule(f, layer);
    radius = std::max({radius, (c.a - centre).norm() + c.radius, (c.b - centre).norm() + c.radius});
  }
  for (size_t k = 1; k < swept.size(); ++k) step = std::max(step, swept[k] - swept[k - 1]);
  return {centre, radius + step};
}

// The first index at or after `from` at which the nondecreasing `sum` exceeds `v` (sum.size() if
// none): std::upper_bound, galloping from `from`, since most jumps are short.
long first_above(const std::vector<double>& sum, long from, double v) {
  const long n = static_cast<long>(sum.size());
  long lo = from, step = 1;
  while (lo < n && !(sum[static_cast<size_t>(lo)] > v)) {
    const long hi = std::min(n, lo + step);
    if (hi == n || sum[static_cast<size_t>(hi)] > v)
      return std::upper_bound(sum.begin() + lo, sum.begin() + hi, v) - sum.begin();
    lo = hi;
    step *= 2;
  }
  return lo;
}

// Samples marked unsafe, 64 to a word: the safe intervals are read off word by word (a move is
// up to a few thousand samples long, and most samples of most looks are safe).
class SampleMask {
 public:
  explicit SampleMask(long n) : n_(n), words_(static_cast<size_t>((n + 63) / 64), 0) {}
  bool test(long k) const { return (words_[w(k)] >> (k & 63)) & 1; }
  void set(long k) { words_[w(k)] |= uint64_t{1} << (k & 63); }
  // Marks [a, b].
  void set(long a, long b) {
    for (; a <= b && (a & 63); ++a) set(a);
    for (; a + 63 <= b; a += 64) words_[w(a)] = ~uint64_t{0};
    for (; a <= b; ++a) set(a);
  }
  // The first sample at or after `k` that is marked (`marked`) or not; n if none.
  long next(long k, bool marked) const {
    while (k < n_) {
      const uint64_t word = (marked ? words_[w(k)] : ~words_[w(k)]) >> (k & 63);
      if (word) return std::min(n_, k + std::countr_zero(word));
      k = (k | 63) + 1;
    }
    return n_;
  }

 private:
  static size_t w(long k) { return static_cast<size_t>(k >> 6); }
  long n_;
  std::vector<uint64_t> words_;
};

}  // namespace

TimedSearch::TimedSearch(const Problem& problem, size_t mover, const Trajectory& tr)
    : TimedSearch(problem, mover, static_cast<long>(tr.samples()),
                  [&tr](size_t who, long k) { return tr.pose(static_cast<size_t>(k), who); }) {}

TimedSearch::TimedSearch(const Problem& problem, size_t mover, long samples, const PoseOf& pose_of)
    : problem_(problem), mover_(mover), grid_(problem, mover) {
  const Scene& s = *problem.scene;
  for (int pk : problem.pairs_of[mover]) {
    Neighbour nb{problem.other(pk, mover), {}, {}, {}, {}, {}, {}, {}, {}};
    for (long k = 0; k < samples; ++k) {
      nb.poses.push_back(pose_of(nb.index, k));
      if (k > 0 && nb.poses[k] != nb.poses[k - 1]) last_ = std::max(last_, k);
    }
    near_.push_back(std::move(nb));
  }
  // Beyond the last sample at which a neighbour moves, every one holds: keep only that far.
  const size_t layers = s.model.layers.size();
  for (Neighbour& nb : near_) {
    const Arm& arm = s.arms[nb.index];
    nb.poses.resize(static_cast<size_t>(std::min(samples, last_ + 1)));
    for (size_t k = 0; k < nb.poses.size(); ++k) {
      const JointPose& q = nb.poses[k];
      const JointPose& next = nb.poses[std::min(k + 1, nb.poses.size() - 1)];
      nb.frames.push_back(arm_frame(arm, q));
      for (const EnvelopeLayer& layer : s.model.layers) {
        nb.capsules.push_back(frame_capsule(nb.frames.back(), layer));
        nb.sweeps.push_back(sweep_bound(arm, layer, next.alpha - q.alpha, next.beta - q.beta));
      }
    }
    for (size_t l = 0; l < layers; ++l) {
      const EnvelopeLayer& layer = s.model.layers[l];
      std::vector<double> sum{0};
      for (size_t k = 1; k < nb.poses.size(); ++k)
        sum.push_back(sum.back() + nb.sweeps[(k - 1) * layers + l]);
      sum.push_back(sum.back());  // holding after the last sample
      const auto [centre, radius] = hull(nb.frames, layer, sum);
      nb.hull_centre.push_back(centre);
      nb.hull_radius.push_back(radius);
      nb.swept.push_back(std::move(sum));
      nb.reach.push_back(arm.l1 + std::max(std::abs(layer.s0_mm), std::abs(layer.s1_mm)) +
                         layer.radius_mm);
    }
  }
}

void TimedSearch::shape(Steps& out) const {
  const Arm& arm = problem_.scene->arms[mover_];
  const std::vector<EnvelopeLayer>& layers = problem_.scene->model.layers;
  const StepPath& path = out.poses;
  out.frames.clear();
  out.capsules.clear();
  out.sweeps.clear();
  out.keep_out = true;
  for (size_t k = 1; k < path.size(); ++k) {
    const JointPose &a = path[k - 1], &b = path[k];
    out.keep_out = out.keep_out && keep_out_clear(arm, a, b);
    out.frames.push_back(arm_frame(arm, a));
    for (const EnvelopeLayer& layer : layers) {
      out.capsules.push_back(frame_capsule(out.frames.back(), layer));
      out.sweeps.push_back(sweep_bound(arm, layer, b.alpha - a.alpha, b.beta - a.beta));
    }
  }
}

void TimedSearch::shape(Units a, Units b, Steps& out) const {
  const long steps = grid_.steps(a, b);
  out.poses.assign(1, JointGrid::pose(a));
  for (long s = 1; s <= steps; ++s) out.poses.push_back(JointGrid::along(a, b, s, steps));
  shape(out);
}

bool TimedSearch::steps_clear(const Steps& steps, long k) const {
  if (!steps.keep_out) return false;
  const Scene& s = *problem_.scene;
  const Arm& arm = s.arms[mover_];
  const size_t layers = s.model.layers.size();
  for (size_t step = 0; step + 1 < steps.poses.size(); ++step) {
    const Motion mine{&arm, steps.poses[step], steps.poses[step + 1]};
    const MotionShape my_shape{&steps.capsules[step * layers], &steps.sweeps[step * layers]};
    const long at = k + static_cast<long>(step);
    const size_t k0 = static_cast<size_t>(std::min(at, last_)),
                 k1 = static_cast<size_t>(std::min(at + 1, last_));
    for (const Neighbour& nb : near_) {
      if (nb.poses.empty()) continue;
      const Motion theirs{&s.arms[nb.index], nb.poses[k0], nb.poses[k1]};
      if (!pair_step_clear(problem_, mine, steps.frames[step], my_shape, theirs, nb.frames[k0],
                           {&nb.capsules[k0 * layers], &nb.sweeps[k0 * layers]}))
        return false;
    }
  }
  return true;
}

bool TimedSearch::follows(const StepPath& path, long start) const {
  Steps steps;
  steps.poses = path;
  shape(steps);
  if (!steps_clear(steps, start)) return false;
  const std::vector<Interval> end = safe_intervals(path.back(), start);
  const long arrive = start + static_cast<long>(path.size()) - 1;
  return !end.empty() && end.back().last == kForever && end.back().first <= arrive;
}

std::vector<TimedSearch::Interval> TimedSearch::safe_intervals(const JointPose& q,
                                                               long from) const {
  const Scene& s = *problem_.scene;
  const Arm& arm = s.arms[mover_];
  const double threshold = problem_.params.guard_clearance_mm;
  const ArmFrame f = arm_frame(arm, q);
  const Motion hold{&arm, q, q};
  const size_t layers = s.model.layers.size();
  // unsafe[k]: holding q from sample k to k + 1 breaks the guard's rule (pair_step_clear) with a
  // neighbour; from the last sample on nothing moves.
  SampleMask unsafe(last_ + 1);
  for (const Neighbour& nb : near_) {
    if (nb.poses.empty()) continue;
    const Arm& theirs = s.arms[nb.index];
    for (size_t l = 0; l < layers; ++l) {
      const EnvelopeLayer& layer = s.model.layers[l];
      const Capsule mine = frame_capsule(f, layer);
      // Is `mine` clear by the threshold of a disc of radius `r` at `centre`? Proved from its
      // centre first, without a root (most neighbours are out of reach: 85 % of 15 million looks
      // on the default field), else measured.
      const double half = 0.5 * std::abs(layer.s1_mm - layer.s0_mm);
      const auto apart = [&](const Vec2& centre, double r) {
        const double by = half + mine.radius + r + threshold + kSlack;
        if ((0.5 * (mine.a + mine.b) - centre).squaredNorm() >= by * by) return true;
        return segment_distance(mine.a, mine.b, centre, centre) - mine.radius - r >= threshold;
      };
      // Out of its reach in every pose it can take.
      if (apart(theirs.base, nb.reach[l])) continue;
      // Clear of every pose it takes, by more than any of its steps could close: every look
      // below would find `now` less the step's sweep at or above the threshold.
      if (apart(nb.hull_centre[l], nb.hull_radius[l])) continue;
      for (long k = std::min(from, last_); k <= last_;) {
        const size_t k0 = static_cast<size_t>(k);
        if (unsafe.test(k)) {
          k = unsafe.next(k, false);
          continue;
        }
        const double now = capsule_clearance(mine, nb.capsules[k0 * layers + l]);
        const std::vector<double>& sum = nb.swept[l];
        if (now < threshold) {
          // Until its capsule has moved by the shortfall it cannot have come clear: every sample
          // before that is unsafe too (most looks here are at a neighbour standing in the way).
          const long until = first_above(sum, k + 1, sum[k0] + (threshold - now) - kSlack) - 1;
          const long end = std::min(until, last_);
          unsafe.set(k, end);
          k = end + 1;
          continue;
        }
        // Every step the capsule's moves since keep within `now` less the threshold passes the
        // guard's quick proof: the first that may not is where to look again.
        const long next = first_above(sum, k + 1, sum[k0] + now - threshold) - 1;
        if (next > k) {
          k = next;
          continue;
        }
        const size_t k1 = static_cast<size_t>(std::min(k + 1, last_));
        const Motion step{&theirs, nb.poses[k0], nb.poses[k1]};
        // (pair_sweep_bound of the hold and the step: the hold sweeps nothing.)
        if (now - nb.sweeps[k0 * layers + l] < threshold &&
            !(problem_.params.async_guard
                  ? swept_apart(hold, step, layer, threshold)
                  : swept_clear(hold, step, layer, threshold,
                                KnownCapsules{&mine, &mine, &nb.capsules[k0 * layers + l],
                                              &nb.capsules[k1 * layers + l]})))
          unsafe.set(k);
        ++k;
      }
    }
  }
  std::vector<Interval> out;
  for (long k = std::min(from, last_);;) {
    const long first = unsafe.next(k, false);
    if (first > last_) break;
    const long end = unsafe.next(first, true);
    // At an unsafe sample it may still be there, leaving at once.
    out.push_back({first, end > last_ ? kForever : end});
    k = end + 1;
  }
  return out;
}

std::optional<StepPath> TimedSearch::path(const JointPose& from, long start, const JointPose& to,
                                          long max_end, int max_nodes, int* spent) const {
  int expanded = 0;
  std::optional<StepPath> out = search(from, start, to, max_end, max_nodes, expanded);
  if (spent) *spent = expanded;
  return out;
}

std::optional<StepPath> TimedSearch::search(const JointPose& from, long start, const JointPose& to,
                                            long max_end, int max_nodes, int& expanded) const {
  // Safe-interval search: a state is a cell and one of its safe intervals, reached as early as
  // possible (waiting within an interval is free), so time adds few states.
  const std::vector<Interval> at_goal = safe_intervals(to, start);
  if (at_goal.empty() || at_goal.back().last != kForever) return std::nullopt;
  const long free = at_goal.back().first;  // held at the goal from here on, clear to the end
  const std::optional<JointGrid::Window> win = grid_.window(JointGrid::units(from));
  if (!win) return std::nullopt;
  const Units goal = JointGrid::units(to);
  std::unordered_map<long, std::vector<Interval>> intervals;
  auto intervals_of = [&](long cell) -> const std::vector<Interval>& {
    auto it = intervals.find(cell);
    if (it == intervals.end())
      it = intervals.emplace(cell, safe_intervals(JointGrid::pose(win->at(cell, grid_)), start))
               .first;
    return it->second;
  };
  struct Node {
    long cell;
    int interval;
    long arrive, depart_parent, parent;  // it left its parent's cell at depart_parent
  };
  std::vector<Node> nodes;
  std::unordered_map<long, long> best;  // (cell, interval) -> earliest arrival pushed
  auto key = [](long cell, int interval) { return (cell << 24) | interval; };
  // (estimated arrival, closer first, earlier first, node): of equal estimates the one nearer the
  // goal goes first, so the search runs towards it rather than wide.
  using Entry = std::tuple<long, long, long, long>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  auto push = [&](long cell, int interval, long arrive, long depart, long parent) {
    const long k = key(cell, interval);
    if (auto it = best.find(k); it != best.end() && it->second <= arrive) return;
    best[k] = arrive;
    nodes.push_back({cell, interval, arrive, depart, parent});
    const long h = grid_.steps(win->at(cell, grid_), goal);
    open.emplace(arrive + h, h, arrive, static_cast<long>(nodes.size()) - 1);
  };
  {
    // It stands at `from` from `start` (its hold there is already decided).
    const std::vector<Interval>& home = intervals_of(win->home());
    int in = -1;
    for (size_t v = 0; v < home.size(); ++v)
      if (home[v].first <= start && start <= home[v].last) in = static_cast<int>(v);
    if (in < 0) return std::nullopt;
    push(win->home(), in, start, start, -1);
  }
  // The first departure in [lo, hi] at which the straight move from `a` to `b` is clear.
  Steps move;
  auto depart = [&](Units a, Units b, long lo, long hi) -> long {
    if (lo > hi) return -1;
    shape(a, b, move);
    // A step into the keep-out fails at every time.
    if (!move.keep_out) return -1;
    for (long t = lo, tries = 0; t <= hi && tries < kMaxDepartures; ++t, ++tries) {
      if (steps_clear(move, t)) return t;
      if (t >= last_) break;  // nothing moves from here on: later is no different
    }
    return -1;
  };
  while (!open.empty()) {
    const long idx = std::get<3>(open.top());
    open.pop();
    const Node node = nodes[static_cast<size_t>(idx)];
    if (best[key(node.cell, node.interval)] < node.arrive) continue;  // a better one was pushed
    if (++expanded > max_nodes) return std::nullopt;
    const Units here = win->at(node.cell, grid_);
    const Interval stay = intervals_of(node.cell)[static_cast<size_t>(node.interval)];
    const long leave_by = std::min(stay.last, max_end);
    if (grid_.near(here, goal)) {
      const long d = grid_.steps(here, goal);
      const long t =
          depart(here, goal, std::max(node.arrive, free - d), std::min(leave_by, max_end - d));
      if (t >= 0) {
        const StepPath tail(move.poses.begin() + 1, move.poses.end());
        std::vector<long> chain;
        for (long x = idx; x >= 0; x = nodes[static_cast<size_t>(x)].parent) chain.push_back(x);
        std::reverse(chain.begin(), chain.end());
        StepPath out{from};
        auto hold_until = [&](long sample) {
          while (start + static_cast<long>(out.size()) - 1 < sample) out.push_back(out.back());
        };
        for (size_t k = 1; k < chain.size(); ++k) {
          const Node& p = nodes[static_cast<size_t>(chain[k - 1])];
          const Node& q = nodes[static_cast<size_t>(chain[k])];
          hold_until(q.depart_parent);
          const Units a = win->at(p.cell, grid_), b = win->at(q.cell, grid_);
          const long steps = grid_.steps(a, b);
          for (long s = 1; s <= steps; ++s) out.push_back(JointGrid::along(a, b, s, steps));
        }
        hold_until(t);
        out.insert(out.end(), tail.begin(), tail.end());
        return out;
      }
    }
    const long row = node.cell / win->count[1], col = node.cell % win->count[1];
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if (!dr && !dc) continue;
        const long r2 = row + dr, c2 = col + dc;
        if (r2 < 0 || r2 >= win->count[0] || c2 < 0 || c2 >= win->count[1]) continue;
        const long n = r2 * win->count[1] + c2;
        const Units there = win->at(n, grid_);
        const long d = grid_.steps(here, there);
        const long h = grid_.steps(there, goal);
        const std::vector<Interval>& theirs = intervals_of(n);
        for (size_t v = 0; v < theirs.size(); ++v) {
          const long lo = std::max(node.arrive, theirs[v].first - d);
          const long hi = std::min({leave_by, theirs[v].last - d, max_end - h - d});
          if (lo > hi) continue;
          if (auto it = best.find(key(n, static_cast<int>(v)));
              it != best.end() && it->second <= lo + d)
            continue;
          const long t = depart(here, there, lo, hi);
          if (t >= 0) push(n, static_cast<int>(v), t + d, t, idx);
        }
      }
  }
  return std::nullopt;
}

}  // namespace fibertwin
