#include "planner/drive.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <optional>

#include "models/drive.h"
#include "models/envelope.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/internal/guard.h"
#include "planner/internal/landing.h"
#include "planner/internal/leg_groups.h"
#include "planner/parallel.h"
#include "planner/planner.h"
#include "scenes/neighbours.h"

namespace fibertwin {

namespace {

// One joint of one positioner: where it is in steps from its start, its last segment, and the
// steps it must end at.
struct JointState {
  double q0 = 0;
  long at = 0;
  int v = 0;
  long goal = 0;
  long low = 0, high = 0;  // the hard stops, in steps from the start
  double end_s = 0;        // the plan has this joint at its goal from then on
  double monotone_s = 0;   // ... and moving only towards it from then on
};

// A unit's next segment and the stop that could follow it, as poses: at most 2 + hi / change
// (MOONS: 5, 250 -> 150 -> 66 -> 0 after the start).
using Tail = std::vector<JointPose>;

// The plan as the drive follows it: each joint's angle averaged over the last `window` seconds.
// A joint cannot take the plan's steps of speed (full speed from rest in one sample); the
// average turns each into a ramp of the rule set's speed change, half a window late, which a
// drive following it can keep within a step or two — every positioner delayed alike, so the
// plan's spacing in time is kept.
class Smoothed {
 public:
  Smoothed(const Trajectory& plan, double window) : plan_(plan), window_(window) {
    const size_t n = plan.positioners;
    integral_[0].assign(plan.samples() * n, 0);
    integral_[1].assign(plan.samples() * n, 0);
    for (size_t k = 1; k < plan.samples(); ++k) {
      const double dt = plan.times[k] - plan.times[k - 1];
      for (size_t i = 0; i < n; ++i) {
        const JointPose a = plan.pose(k - 1, i), b = plan.pose(k, i);
        integral_[0][k * n + i] = integral_[0][(k - 1) * n + i] + 0.5 * dt * (a.alpha + b.alpha);
        integral_[1][k * n + i] = integral_[1][(k - 1) * n + i] + 0.5 * dt * (a.beta + b.beta);
      }
    }
  }
  /// Positioner i's smoothed pose at plan time t.
  JointPose pose(size_t i, double t) const {
    const Where hi = locate(t);
    if (window_ <= 0) return point(hi, i);
    const Where lo = locate(t - window_);
    return {(integral(hi, i, 0) - integral(lo, i, 0)) / window_,
            (integral(hi, i, 1) - integral(lo, i, 1)) / window_};
  }

 private:
  struct Where {
    double t = 0;  // the query time, may be before 0 or after the end
    size_t k = 0;  // the sample at or before t
    double f = 0;
  };
  Where locate(double t) const {
    const std::vector<double>& ts = plan_.times;
    Where w{t, 0, 0};
    if (t <= ts.front() || ts.size() < 2) return w;
    if (t >= ts.back()) {
      w.k = ts.size() - 1;
      return w;
    }
    w.k = static_cast<size_t>(std::upper_bound(ts.begin(), ts.end(), t) - ts.begin()) - 1;
    w.f = (t - ts[w.k]) / (ts[w.k + 1] - ts[w.k]);
    return w;
  }
  JointPose point(const Where& w, size_t i) const {
    const JointPose a = plan_.pose(w.k, i);
    if (w.f == 0) return a;
    const JointPose b = plan_.pose(w.k + 1, i);
    return {a.alpha + w.f * (b.alpha - a.alpha), a.beta + w.f * (b.beta - a.beta)};
  }
  // The integral of the joint's angle from time 0 to w.t (the first pose before 0, the last
  // after the end).
  double integral(const Where& w, size_t i, int joint) const {
    const size_t n = plan_.positioners;
    const std::vector<double>& ts = plan_.times;
    const auto value = [&](const JointPose& p) { return joint == 0 ? p.alpha : p.beta; };
    if (w.t <= ts.front()) return (w.t - ts.front()) * value(plan_.pose(0, i));
    const double base = integral_[joint][w.k * n + i];
    const double t0 = ts[w.k];
    const JointPose here = point(w, i);
    if (w.k + 1 >= ts.size()) return base + (w.t - t0) * value(here);
    return base + 0.5 * (w.t - t0) * (value(plan_.pose(w.k, i)) + value(here));
  }

  const Trajectory& plan_;
  double window_;
  std::vector<double> integral_[2];
};

double angle(const JointPose& p, int joint) {
  return joint == 0 ? p.alpha : p.beta;
}

// The allowed next steps from speed v, as at most three intervals [lo, hi].
int intervals(const NextSteps& n, std::array<std::array<int, 2>, 3>& out) {
  int count = 0;
  if (n.rest) out[count++] = {0, 0};
  if (n.lo <= n.hi) out[count++] = {n.lo, n.hi};
  if (n.back_lo < n.back_hi || (n.back_lo == n.back_hi && n.back_lo != 0))
    out[count++] = {n.back_lo, n.back_hi};
  return count;
}

// How close the joint can come to `aim` in the segment after one of `s` steps.
double next_miss(const JointDrive& d, long at, int s, double aim) {
  std::array<std::array<int, 2>, 3> in{};
  const int count = intervals(next_steps(d, s), in);
  double best = 1e300;
  for (int c = 0; c < count; ++c) {
    const double want = aim - static_cast<double>(at);
    const double x = std::clamp(want, static_cast<double>(in[c][0]), static_cast<double>(in[c][1]));
    best = std::min(best, std::abs(want - x));
  }
  return best;
}

// The next segment of one joint: following the plan (`aim1` at the segment's end, `aim2` one
// later); once the plan only comes closer to the goal, so that it can still stop exactly there
// (`approach`); once the plan is at its goal, landing there.
int choose(const JointDrive& d, const LandingTable& table, const JointState& j, double aim1,
           double aim2, bool approach, bool landing, bool overshoot) {
  const long remaining = j.goal - j.at;
  const int sign = remaining < 0 ? -1 : 1;
  const long left = std::abs(remaining);
  if (landing) aim1 = aim2 = static_cast<double>(j.goal);
  if (landing && remaining == 0 && j.v == 0) return 0;
  const auto in_range = [&](int s) {
    const long to = j.at + s, stop = to + brake_distance(d, s);
    return to >= j.low && to <= j.high && stop >= j.low && stop <= j.high;
  };
  const auto lands = [&](int s) {
    if (s == 0) return remaining == 0 || table.can_land(0, left);
    if ((s < 0 ? -1 : 1) != sign || std::abs(s) > left) return false;
    return table.can_land(std::abs(s), left - std::abs(s));
  };
  std::array<std::array<int, 2>, 3> in{};
  const int count = intervals(next_steps(d, j.v), in);
  bool found = false;
  int best = 0;
  double best_cost = 0;
  for (int c = 0; c < count; ++c)
    for (int s = in[c][0]; s <= in[c][1]; ++s) {
      if (!in_range(s) || ((approach || landing) && !lands(s))) continue;
      const double cost =
          std::abs(static_cast<double>(j.at + s) - aim1) + next_miss(d, j.at + s, s, aim2);
      if (!found || cost < best_cost || (cost == best_cost && std::abs(s) < std::abs(best))) {
        found = true;
        best = s;
        best_cost = cost;
      }
    }
  if (found) return best;
  if (j.v != 0) return brake_step(d, j.v);
  // At rest too close to land straight: step back once, then come in — or, where `overshoot`,
  // go past the goal and come back; each the other where the first would leave the joint's range
  // (random seed 27: unit 38 27 alpha steps short, its hard stop behind it).
  if (!landing) return 0;
  const auto past = [&]() {
    for (long k = left + d.lo; k <= std::min(d.hi, d.change); ++k)
      if (in_range(sign * static_cast<int>(k)) && table.can_land(0, k - left))
        return sign * static_cast<int>(k);
    // Too close to go past and land back from one segment (fewer than the least speed, but more
    // than the largest first segment leaves for the way back): go past by less, stop, and then
    // step away once more before coming back (random seed 26: unit 31 40 beta steps short, its way
    // back blocked by neighbour 43, which waits for it).
    for (long k = std::max<long>(d.lo, left + 1); k <= std::min(d.hi, d.change); ++k)
      if (in_range(sign * static_cast<int>(k))) return sign * static_cast<int>(k);
    return 0;
  };
  const auto back = [&]() {
    for (int k = d.lo; k <= std::min(d.hi, d.change); ++k)
      if (in_range(-sign * k) && table.can_land(0, left + k)) return -sign * k;
    return 0;
  };
  const int first = overshoot ? past() : back();
  return first != 0 ? first : overshoot ? back() : past();
}

// One leg: follows `plan` for at most `segments` segments; stops early once every unit has been
// at rest for a second with some not at their goals (they hold each other: the next leg plans
// again from there).
// Steps count from `origin` (the first leg's start), so that every leg's poses are the ones the
// waveform replays, bit for bit.
DriveResult drive_leg(const Scene& scene, const Trajectory& plan, const PlannerParams& params,
                      long segments, const Trajectory& origin, std::vector<uint8_t>& there) {
  FIBERTWIN_DEMAND(plan.positioners == scene.arms.size() && plan.samples() > 0,
                   "drive_plan: a trajectory of another scene");
  const DriveRules& rules = *scene.model.drive;
  const JointDrive drive[2] = {joint_drive(scene.model, 0), joint_drive(scene.model, 1)};
  const LandingTable table[2] = {LandingTable(drive[0]), LandingTable(drive[1])};
  const size_t n = scene.arms.size();
  const double T = rules.segment_s;

  Problem guard;
  guard.scene = &scene;
  guard.params = params;
  guard.pairs = neighbour_pairs(scene.arms, scene.model);
  guard.pairs_of.assign(n, {});
  for (size_t k = 0; k < guard.pairs.size(); ++k) {
    guard.pairs_of[static_cast<size_t>(guard.pairs[k].first)].push_back(static_cast<int>(k));
    guard.pairs_of[static_cast<size_t>(guard.pairs[k].second)].push_back(static_cast<int>(k));
  }

  std::vector<std::array<JointState, 2>> state(n);
  const size_t last = plan.samples() - 1;
  for (size_t i = 0; i < n; ++i)
    for (int joint = 0; joint < 2; ++joint) {
      JointState& j = state[i][joint];
      const double step = drive[joint].rad_per_step;
      const JointLimits& limits = joint == 0 ? scene.arms[i].alpha : scene.arms[i].beta;
      j.q0 = angle(origin.pose(0, i), joint);
      j.at = std::lround((angle(plan.pose(0, i), joint) - j.q0) / step);
      j.goal = std::lround((angle(plan.pose(last, i), joint) - j.q0) / step);
      j.low = static_cast<long>(std::ceil((limits.min - j.q0) / step - 1e-9));
      j.high = static_cast<long>(std::floor((limits.max - j.q0) / step + 1e-9));
      for (size_t k = last; k > 0; --k)
        if (std::abs(angle(plan.pose(k - 1, i), joint) - angle(plan.pose(last, i), joint)) >
            step / 2) {
          j.end_s = plan.times[k];
          break;
        }
      // The last sample interval that moves away from the goal ends the plan's last reversal.
      const double goal_angle = angle(plan.pose(last, i), joint);
      for (size_t k = last; k > 0; --k) {
        const double before = angle(plan.pose(k - 1, i), joint),
                     after = angle(plan.pose(k, i), joint);
        if (std::abs(goal_angle - after) > std::abs(goal_angle - before) + 1e-12) {
          j.monotone_s = plan.times[k];
          break;
        }
      }
    }
  const auto pose_of = [&](size_t i, long alpha, long beta) {
    return JointPose{
        quantize_angle(state[i][0].q0 + static_cast<double>(alpha) * drive[0].rad_per_step),
        quantize_angle(state[i][1].q0 + static_cast<double>(beta) * drive[1].rad_per_step)};
  };
  // The plan's final poses rounded to motor steps: the planner may end a pair at the guard's
  // clearance itself, and rounding moves each fiber by up to 0.002 mm, so two goals can break
  // the guard together and the unit that comes second can never land (random seed 47: unit 130,
  // 69 beta steps short beside unit 93). Such a unit lands one or two steps off instead, on the
  // nearest step pose clear of every neighbour's goal with its fiber still on target. A unit
  // already at its goal keeps it (a step or two is no move a joint can make).
  {
    const auto goal_pose = [&](size_t i) { return pose_of(i, state[i][0].goal, state[i][1].goal); };
    const auto clear_of_goals = [&](size_t i, const JointPose& q) {
      for (int pk : guard.pairs_of[i]) {
        const size_t o = guard.other(pk, i);
        const JointPose qo = goal_pose(o);
        const Motion mi{&scene.arms[i], q, q}, mo{&scene.arms[o], qo, qo};
        if (!pair_step_clear(guard, mi, arm_frame(scene.arms[i], q), mo,
                             arm_frame(scene.arms[o], qo)))
          return false;
      }
      return true;
    };
    for (size_t i = 0; i < n; ++i) {
      std::array<JointState, 2>& j = state[i];
      if (!scene.layout.positioners[i].enabled || (j[0].at == j[0].goal && j[1].at == j[1].goal))
        continue;
      if (!fiber_on_target(scene, i, goal_pose(i)) || clear_of_goals(i, goal_pose(i))) continue;
      bool moved = false;
      for (int r = 1; r <= 2 && !moved; ++r)
        for (int da = -r; da <= r && !moved; ++da)
          for (int db = -r; db <= r && !moved; ++db) {
            if (std::max(std::abs(da), std::abs(db)) != r) continue;
            const long ga = j[0].goal + da, gb = j[1].goal + db;
            if (ga < j[0].low || ga > j[0].high || gb < j[1].low || gb > j[1].high) continue;
            const JointPose q = pose_of(i, ga, gb);
            if (!fiber_on_target(scene, i, q) || !clear_of_goals(i, q)) continue;
            j[0].goal = ga;
            j[1].goal = gb;
            moved = true;
          }
    }
  }
  const auto tail_of = [&](size_t i, std::array<int, 2> s, Tail& tail) {
    long at[2] = {state[i][0].at, state[i][1].at};
    int size = 0;
    tail[size++] = pose_of(i, at[0], at[1]);
    while (s[0] != 0 || s[1] != 0) {
      for (int joint = 0; joint < 2; ++joint) {
        at[joint] += s[joint];
        s[joint] = brake_step(drive[joint], s[joint]);
      }
      FIBERTWIN_DEMAND(static_cast<size_t>(size) < tail.size(),
                       "drive: a stop longer than its tail");
      tail[size++] = pose_of(i, at[0], at[1]);
    }
    for (size_t m = static_cast<size_t>(size); m < tail.size(); ++m) tail[m] = tail[size - 1];
    return size;
  };

  DriveResult result;
  Trajectory& out = result.trajectory;
  out.positioners = n;
  const auto record = [&](double t) {
    out.times.push_back(t);
    for (size_t i = 0; i < n; ++i) {
      const JointPose p = pose_of(i, state[i][0].at, state[i][1].at);
      out.alpha.push_back(p.alpha);
      out.beta.push_back(p.beta);
    }
  };
  record(0);

  std::vector<double> worst(n, 0);
  std::vector<std::array<int, 2>> next(n);
  std::vector<uint8_t> braking(n, 0);
  size_t tail_length = 2;
  for (const JointDrive& d : drive)
    tail_length = std::max(tail_length, static_cast<size_t>(3 + (d.hi + d.change - 1) / d.change));
  if (tail_length > 64)
    throw InputError("the drive rule set '" + rules.name + "' takes " +
                     std::to_string(tail_length - 2) +
                     " segments to stop from full speed; plan --drive takes at most 62");
  std::vector<Tail> tails(n, Tail(tail_length));
  std::vector<int> tail_size(n, 1);
  std::vector<double> behind(n, 0);
  // Segments in which the guard held a unit at rest that wanted to move. A unit too close to its
  // goal to land straight must first step back or go past it, and where one way is blocked by a
  // neighbour already home, the other may not be; near its goal, both joints at once may meet a
  // neighbour where one at a time does not. Each hold tries the next way: the four combinations
  // of the two joints' ways in, then each again with alpha alone and with beta alone (random
  // seeds 4 and 20, docs/performance.md "The driver's move").
  std::vector<int> held(n, 0);
  constexpr int kWaysIn = 12;  // 4 combinations x (both joints, alpha alone, beta alone)
  // Each unit's plan clock runs with the segments but no more than `slack` ahead of a
  // neighbour's, and one the guard holds back stops its clock: who passes whom first in the plan
  // is kept through short holds. No clock falls more than `lag` behind the segments, so one
  // unit held for good does not stop the plane (the next leg sees to it).
  // Measured (docs/performance.md, "The driver's move"): 1 s and two segments did best of
  // 0.5-2 s and one to four segments.
  const double slack = 2 * T, lag = 1.0;
  std::vector<double> clock(n, 0), next_clock(n, 0);
  // The window of a ramp from rest to full speed, the slower joint's.
  const double window = T * std::max(static_cast<double>(drive[0].hi) / drive[0].change,
                                     static_cast<double>(drive[1].hi) / drive[1].change);
  Smoothed s1(plan, window), sp(plan, 0);
  const long stop_by = segments;
  const long stall = static_cast<long>(std::ceil(1.0 / T));
  long resting = 0;
  // Whether the guard held, in the segment before, a unit at rest that has not yet tried every
  // way in (kWaysIn): the leg goes on while one has (before, a plane at rest for a
  // second ended the leg after eight of them).
  bool trying = false;
  for (long k = 0;; ++k) {
    bool done = true, rest = true;
    for (size_t i = 0; i < n; ++i)
      for (int joint = 0; joint < 2; ++joint) {
        rest = rest && state[i][joint].v == 0;
        done = done && state[i][joint].v == 0 && state[i][joint].at == state[i][joint].goal;
      }
    resting = rest ? resting + 1 : 0;
    // Held still for a second past the plan's end, with some still short: no one will move.
    if (!done && resting >= stall && !trying &&
        static_cast<double>(k) * T > plan.times.back() + window)
      break;
    // Past the leg's last segment every joint brakes (and then holds).
    const bool out_of_time = k + 4 >= stop_by;
    if (done || (out_of_time && std::all_of(state.begin(), state.end(), [](const auto& s) {
                   return s[0].v == 0 && s[1].v == 0;
                 })))
      break;
    const double t1 = static_cast<double>(k + 1) * T;
    for (size_t i = 0; i < n; ++i) {
      double limit = clock[i] + T;
      for (int p : guard.pairs_of[i]) limit = std::min(limit, clock[guard.other(p, i)] + slack);
      next_clock[i] = std::max({clock[i], limit, t1 - lag});
    }
    parallel_for(params.threads, static_cast<long>(n), 256, [&](long li) {
      const size_t i = static_cast<size_t>(li);
      const double tau = next_clock[i];
      const JointPose a1 = s1.pose(i, tau), a2 = s1.pose(i, tau + T);
      // Which joint goes in alone (0: both, 1: alpha, 2: beta) for a unit held at rest near its
      // goal (two segments at full speed), where the plan has it there.
      int alone = 0;
      {
        const auto near_goal = [&](int joint) {
          const JointState& j = state[i][joint];
          return j.v == 0 && tau >= j.end_s + window &&
                 std::abs(j.goal - j.at) <= 2 * drive[joint].hi;
        };
        if (near_goal(0) && near_goal(1)) alone = (held[i] / 4) % 3;
      }
      for (int joint = 0; joint < 2; ++joint) {
        const JointState& j = state[i][joint];
        const double step = drive[joint].rad_per_step;
        if (!scene.layout.positioners[i].enabled) {
          next[i][joint] = 0;
        } else if (out_of_time) {
          next[i][joint] = brake_step(drive[joint], j.v);
        } else if (alone == 2 - joint) {
          next[i][joint] = 0;
        } else {
          next[i][joint] = choose(drive[joint], table[joint], j, (angle(a1, joint) - j.q0) / step,
                                  (angle(a2, joint) - j.q0) / step, tau >= j.monotone_s + window,
                                  tau >= j.end_s + window, ((held[i] >> joint) & 1) != 0);
        }
      }
      braking[i] = 0;
      behind[i] = 0;
      for (int joint = 0; joint < 2; ++joint)
        behind[i] += std::abs((angle(a1, joint) - state[i][joint].q0) / drive[joint].rad_per_step -
                              static_cast<double>(state[i][joint].at));
      tail_size[i] = tail_of(i, next[i], tails[i]);
    });
    // The guard: a pair is safe when its two next segments and the stops after them stay clear.
    // Those of a pair that is not brake as hard as they may (whose stop was proved safe with the
    // segment before); repeat until every pair is proved or both its units brake.
    std::vector<int> pending;
    for (size_t p = 0; p < guard.pairs.size(); ++p) {
      const auto [i, j] = guard.pairs[p];
      if (tail_size[static_cast<size_t>(i)] > 1 || tail_size[static_cast<size_t>(j)] > 1)
        pending.push_back(static_cast<int>(p));
    }
    std::vector<uint8_t> fails;
    while (!pending.empty()) {
      fails.assign(pending.size(), 0);
      parallel_for(params.threads, static_cast<long>(pending.size()), 64, [&](long q) {
        const auto [pi, pj] = guard.pairs[static_cast<size_t>(pending[static_cast<size_t>(q)])];
        const size_t a = static_cast<size_t>(pi), b = static_cast<size_t>(pj);
        const int len = std::max(tail_size[a], tail_size[b]);
        for (int m = 0; m + 1 < len; ++m) {
          const Motion ma{&scene.arms[a], tails[a][m], tails[a][m + 1]};
          const Motion mb{&scene.arms[b], tails[b][m], tails[b][m + 1]};
          if (!pair_step_clear(guard, ma, arm_frame(scene.arms[a], ma.from), mb,
                               arm_frame(scene.arms[b], mb.from))) {
            fails[static_cast<size_t>(q)] = 1;
            return;
          }
        }
      });
      std::vector<int> braked;
      for (size_t q = 0; q < pending.size(); ++q) {
        if (!fails[q]) continue;
        const auto [pi, pj] = guard.pairs[static_cast<size_t>(pending[q])];
        // One of the two brakes, the one less behind the plan (the other may then pass; if not,
        // the pair fails again and it brakes too): braking both would hold two units that wait
        // for each other forever.
        const size_t a = static_cast<size_t>(pi), b = static_cast<size_t>(pj);
        size_t i = a;
        if (braking[a] ||
            (!braking[b] && (behind[b] < behind[a] || (behind[b] == behind[a] && b > a))))
          i = b;
        if (braking[i]) continue;
        braking[i] = 1;
        ++result.guard_stops;
        for (int joint = 0; joint < 2; ++joint)
          next[i][joint] = brake_step(drive[joint], state[i][joint].v);
        tail_size[i] = tail_of(i, next[i], tails[i]);
        braked.push_back(static_cast<int>(i));
      }
      pending.clear();
      for (int u : braked)
        for (int p : guard.pairs_of[static_cast<size_t>(u)]) pending.push_back(p);
      std::sort(pending.begin(), pending.end());
      pending.erase(std::unique(pending.begin(), pending.end()), pending.end());
    }
    trying = false;
    for (size_t i = 0; i < n; ++i)
      if (braking[i] && state[i][0].v == 0 && state[i][1].v == 0)
        trying = ++held[i] <= kWaysIn || trying;
    for (size_t i = 0; i < n; ++i)
      for (int joint = 0; joint < 2; ++joint) {
        state[i][joint].at += next[i][joint];
        state[i][joint].v = next[i][joint];
      }
    record(t1);
    {
      const double far = std::max(drive[0].hi, drive[1].hi);
      for (size_t i = 0; i < n; ++i)
        clock[i] = braking[i] && behind[i] > far ? std::max(clock[i], t1 - lag) : next_clock[i];
    }
    for (size_t i = 0; i < n; ++i) {
      const JointPose p = pose_of(i, state[i][0].at, state[i][1].at);
      worst[i] =
          std::max(worst[i], (fiber_position(scene.arms[i], p) -
                              fiber_position(scene.arms[i], sp.pose(i, clock[i] - window / 2)))
                                 .norm());
    }
  }
  there.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    there[i] = state[i][0].at == state[i][0].goal && state[i][1].at == state[i][1].goal;
    if (there[i])
      ++result.landed;
    else
      result.short_ids.push_back(scene.layout.positioners[i].id);
    result.max_deviation_mm = std::max(result.max_deviation_mm, worst[i]);
    result.mean_deviation_mm += worst[i] / static_cast<double>(std::max<size_t>(n, 1));
  }
  result.makespan_s = out.times.back();
  result.planned_makespan_s = plan.times.back();
  return result;
}

}  // namespace

// How a later leg is planned, tried in turn until the driven leg puts on target every fiber its
// plans reach: as the first leg was, then at half the speed, then with 0.3 mm of guard clearance. A
// short plan of a few units can still be one the drive cannot follow (a quick turn close by a
// neighbour); slower or wider, it follows. Measured on the nine 2016 fields and five random ones
// (docs/performance.md, "The driver's move").
struct LegPlan {
  double speed = 1;
  double clearance_mm = 0;  // 0: the plan's own
};
constexpr LegPlan kLegPlans[] = {{1, 0}, {0.5, 0}, {1, 0.3}};

DriveResult drive_plan(const Scene& scene, const Trajectory& plan, const PlannerParams& params) {
  const long segments = segment_rules(scene.model, "plan --drive").max_segments;
  const double T = scene.model.drive->segment_s;
  const size_t n = scene.arms.size();
  std::vector<uint8_t> there;
  DriveResult result = drive_leg(scene, plan, params, segments, plan, there);
  std::vector<std::vector<size_t>> near(n);
  for (const auto& [a, b] : neighbour_pairs(scene.arms, scene.model)) {
    near[static_cast<size_t>(a)].push_back(static_cast<size_t>(b));
    near[static_cast<size_t>(b)].push_back(static_cast<size_t>(a));
  }
  const auto on_target = [&](const Trajectory& t) {
    return fibers_on_target(scene, t, t.samples() - 1);
  };
  const int wanted = on_target(plan);
  // Units that the drive left holding each other (it could not follow a quick turn of the plan
  // that let them pass) get a plan of their own from where they stand, the others holding at
  // their goals, and that plan is driven in turn: a few legs at most, within the segments left.
  // Each group of the new leg starts once it and its neighbours have stopped (leg_groups.h).
  for (int leg = 1; leg < 3 && !result.short_ids.empty(); ++leg) {
    const Trajectory& tr = result.trajectory;
    const std::vector<long> ends = move_ends(tr);
    long earliest = segments;
    for (size_t i = 0; i < n; ++i)
      if (!there[i]) earliest = std::min(earliest, group_start(ends, near, {i}));
    if (earliest + 16 > segments) break;
    Scene from = scene;
    const size_t last = tr.samples() - 1;
    for (size_t i = 0; i < n; ++i) {
      from.start[i] = tr.pose(last, i);
      from.layout.positioners[i].start = from.start[i];
    }
    // The first of the leg's plans that puts the most fibers on target.
    struct Joined {
      Trajectory trajectory;
      std::vector<uint8_t> there;
      DriveResult drive;
      int on = -1, landed = 0;
    } best;
    int reachable = 0;  // the most any of the leg's plans puts on target
    for (const LegPlan& how : kLegPlans) {
      Scene slower = from;
      for (Arm& a : slower.arms) a.alpha.max_speed *= how.speed, a.beta.max_speed *= how.speed;
      PlannerParams p = params;
      if (how.clearance_mm > 0) p.guard_clearance_mm = how.clearance_mm;
      const PlanResult again = fibertwin::plan(make_problem(slower, p));
      Joined j;
      std::vector<uint8_t> there_next, placed;
      j.drive = drive_leg(from, again.trajectory, params, segments - earliest, plan, there_next);
      j.trajectory = join_groups(tr, j.drive.trajectory, near, segments, T, placed);
      j.there.resize(n);
      for (size_t i = 0; i < n; ++i) j.there[i] = placed[i] ? there_next[i] : there[i];
      j.on = on_target(j.trajectory);
      j.landed = static_cast<int>(std::count(j.there.begin(), j.there.end(), 1));
      reachable = std::max(reachable, on_target(again.trajectory));
      // A leg plan that leaves short a fiber the plan put on target does not end the tries: a
      // slower plan may bring it (2016 field 8 since compaction before the finishing searches).
      const bool all = j.on >= std::max(reachable, wanted);
      if (j.on > best.on) best = std::move(j);
      if (all) break;
    }
    const int on = on_target(tr);
    // A leg that puts no more fibers on target is kept only for more units landed, and not where
    // it moved a fiber off its target to land another (the leg's plan may leave a unit it moved
    // aside short of its target, and at that plan's end it counts as landed).
    bool moved_off = false;
    for (size_t i = 0; i < n && !moved_off; ++i)
      moved_off =
          fiber_on_target(scene, i, tr.pose(tr.samples() - 1, i)) &&
          !fiber_on_target(scene, i, best.trajectory.pose(best.trajectory.samples() - 1, i));
    if (best.on < on || (best.on == on && (best.landed <= result.landed || moved_off))) break;
    result.trajectory = std::move(best.trajectory);
    there = std::move(best.there);
    result.landed = best.landed;
    result.short_ids.clear();
    for (size_t i = 0; i < n; ++i)
      if (!there[i]) result.short_ids.push_back(scene.layout.positioners[i].id);
    result.guard_stops += best.drive.guard_stops;
    result.max_deviation_mm = std::max(result.max_deviation_mm, best.drive.max_deviation_mm);
    ++result.legs;
  }
  // The move ends with its last motion, not with the second everyone held to end a leg.
  end_with_last_move(result.trajectory);
  result.makespan_s = result.trajectory.times.back();
  return result;
}

DriveResult drive_in_place(const Scene& scene, PlanResult& planned, const PlannerParams& params) {
  DriveResult driven = drive_plan(scene, planned.trajectory, params);
  // Compaction times some passes to the sample, and a drive that follows them late meets the
  // neighbour the plan had already passed: where the driven move leaves short fibers the plan
  // put on target, the plan without compaction is driven as well, and then, where that too
  // leaves some short, the plan at half the time step (its turns and passes smoother to follow;
  // its later legs planned the same way), with compaction and then without. The better is kept:
  // more fibers on target, then the shorter move. Measured in docs/performance.md ("The driver's
  // move": 2016 field 9, random seeds 4, 6-10 and 25); half the step for every field drives fewer
  // home (2016 fields 5 and 7).
  const auto on_target = [&](const Trajectory& t) {
    return fibers_on_target(scene, t, t.samples() - 1);
  };
  const int reached = on_target(planned.trajectory);
  std::optional<PlanResult> replan;
  const auto try_plan = [&](const PlannerParams& how, const PlannerParams& legs,
                            const char* followed) {
    PlanResult other = fibertwin::plan(make_problem(scene, how));
    DriveResult d = drive_plan(scene, other.trajectory, legs);
    d.followed = followed;
    const int a = on_target(d.trajectory), b = on_target(driven.trajectory);
    if (a > b || (a == b && d.makespan_s < driven.makespan_s)) {
      replan = std::move(other);
      driven = std::move(d);
    }
  };
  if (params.compact && on_target(driven.trajectory) < reached) {
    PlannerParams plain = params;
    plain.compact = false;
    try_plan(plain, params, "plan without compaction");
  }
  if (on_target(driven.trajectory) < reached) {
    PlannerParams finer = params;
    finer.dt_s = params.dt_s / 2;
    try_plan(finer, finer, "plan at half the time step");
    if (params.compact && on_target(driven.trajectory) < reached) {
      finer.compact = false;
      try_plan(finer, finer, "plan at half the time step without compaction");
    }
  }
  // The driver's move may not follow the plan exactly, so it is checked as any trajectory.
  const CheckResult c = check_trajectory(scene, driven.trajectory, params.threads);
  if (!c.collisions.empty() || !c.violations.empty()) {
    throw InternalError("plan --drive: the driver's move fails check (" +
                        std::to_string(c.collisions.size()) + " collisions, " +
                        std::to_string(c.violations.size()) +
                        " violations; first: " + first_problem(c) + "); nothing written");
  }
  if (replan) planned = std::move(*replan);
  planned.trajectory = driven.trajectory;
  planned.min_clearance_mm = c.min_clearance_mm;
  planned.makespan_s = driven.makespan_s;
  const size_t last = planned.trajectory.samples() - 1;
  planned.steps = static_cast<int>(last);
  // The report's convergence over time, of the driven move's samples (the plan's had its own).
  planned.converged_count = fibers_on_target(scene, planned.trajectory);
  for (size_t i = 0; i < scene.arms.size(); ++i) {
    const JointPose end = planned.trajectory.pose(last, i);
    if (planned.outcome[i] == Outcome::kConverged && !fiber_on_target(scene, i, end))
      planned.outcome[i] = Outcome::kDeadlocked;
    // The report's error is where the driven fiber ends, not where the plan's did.
    if (scene.target_of[i] >= 0 && i < planned.final_error_mm.size())
      planned.final_error_mm[i] = fiber_error_mm(scene, i, end);
  }
  return driven;
}

}  // namespace fibertwin
