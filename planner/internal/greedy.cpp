#include "planner/internal/greedy.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "models/error.h"
#include "planner/internal/grid_step.h"
#include "planner/internal/guard.h"

namespace fibertwin {

namespace {

// A positioner at its goal makes way when a neighbour is within this of the guard clearance
// (kaiju: 20 of its 0.1 degree steps at the arm's tip, about 0.5 mm).
constexpr double kEncroachMm = 0.5;
// How often a positioner making way takes the move furthest from its neighbours rather than the
// one closest to its goal (kaiju's phobia, as SDSS-V runs it).
constexpr double kPhobia = 0.3;

// SplitMix64: the draws are a function of (step, positioner) only.
uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
double unit(uint64_t h) {
  return static_cast<double>(h >> 11) * 0x1.0p-53;
}

// A joint's three choices: back, held, on by a full step, none past its goal or a hard stop.
std::array<double, 3> joint_choices(double now, double goal, const JointLimits& limits, double dt) {
  const double full = limits.max_speed * dt * (1 - 1e-9);
  std::array<double, 3> out{};
  for (int s = -1; s <= 1; ++s) {
    const bool towards = s * (goal - now) > 0;
    // The goal exactly where it is in reach (a step to it may end on a hard stop).
    double v = s == 0                                    ? now
               : towards && std::abs(goal - now) <= full ? goal
                                                         : step_on_grid(now, s * full, limits, dt);
    if (towards && s * (v - goal) > 0) v = goal;
    out[static_cast<size_t>(s + 1)] = v;
  }
  return out;
}

double goal_distance(const Arm& arm, const JointPose& q, const JointPose& goal) {
  const double a = (q.alpha - goal.alpha) / arm.alpha.max_speed;
  const double b = (q.beta - goal.beta) / arm.beta.max_speed;
  return a * a + b * b;
}

}  // namespace

Descent descend_greedy(const Problem& p, const std::vector<JointPose>& from, long max_steps) {
  const Scene& s = *p.scene;
  const size_t n = p.size(), layers = s.model.layers.size();
  const double dt = p.params.dt_s;
  // A positioner making way comes no closer to its goal while it lets another by: the stall
  // time of the way back is the longer of the two.
  const double stall_s = std::max(p.params.stall_time_s, p.params.arrival_stall_s);
  const long stall_steps = std::max(1L, static_cast<long>(std::ceil(stall_s / dt)));
  FIBERTWIN_DEMAND(from.size() == n, "descend_greedy: one start pose per positioner");

  Descent d;
  Trajectory& tr = d.trajectory;
  tr.positioners = n;
  std::vector<JointPose> pose = from, next = from;
  auto home = [&](size_t i) { return pose[i] == p.goal[i]; };

  std::vector<double> clearance;
  pair_clearances(p, pose, clearance);
  std::vector<uint8_t> far(clearance.size(), 0);
  d.min_clearance_mm.assign(layers, 1e300);
  for (size_t x = 0; x < clearance.size(); ++x)
    d.min_clearance_mm[x % layers] = std::min(d.min_clearance_mm[x % layers], clearance[x]);
  record_sample(tr, 0, pose);

  std::vector<ArmFrame> frame(n);
  for (size_t i = 0; i < n; ++i) frame[i] = arm_frame(s.arms[i], pose[i]);
  std::vector<long> decided(n, -1);
  std::vector<uint8_t> nudging(n, 0);
  std::vector<double> best(n);
  for (size_t i = 0; i < n; ++i) best[i] = goal_distance(s.arms[i], pose[i], p.goal[i]);
  std::vector<size_t> order;
  for (size_t i = 0; i < n; ++i)
    if (p.movable(i)) order.push_back(i);
  std::vector<int> updated;
  const double encroach = p.params.guard_clearance_mm + kEncroachMm;

  // How far any point of a capsule can move in one step (both joints a full step), per layer:
  // a pair whose clearance before the step exceeds the two reaches by the guard clearance is
  // clear whatever the two do (most pairs, most steps), without a look at the moves.
  std::vector<double> reach(n * layers);
  for (size_t i = 0; i < n; ++i)
    for (size_t l = 0; l < layers; ++l)
      reach[i * layers + l] =
          sweep_bound(s.arms[i], s.model.layers[l], s.arms[i].alpha.max_speed * dt,
                      s.arms[i].beta.max_speed * dt);
  const double threshold = p.params.guard_clearance_mm;
  auto apart = [&](int k, size_t i, size_t j) {
    for (size_t l = 0; l < layers; ++l)
      if (!(clearance[static_cast<size_t>(k) * layers + l] - reach[i * layers + l] -
                reach[j * layers + l] >=
            threshold))
        return false;
    return true;
  };

  auto encroached = [&](size_t i) {
    for (int k : p.pairs_of[i])
      for (size_t l = 0; l < layers; ++l)
        if (clearance[static_cast<size_t>(k) * layers + l] < encroach) return true;
    return false;
  };
  // Whether i's move to q keeps out of its keep-out and clears every neighbour's move this step
  // (a neighbour yet to move holds; it checks against i's move when it moves).
  auto clear = [&](size_t i, const JointPose& q, long step) {
    if (!keep_out_clear(s.arms[i], pose[i], q)) return false;
    const Motion mi{&s.arms[i], pose[i], q};
    for (int k : p.pairs_of[i]) {
      const size_t j = p.other(k, i);
      if (apart(k, i, j)) continue;
      const Motion mj{&s.arms[j], pose[j], decided[j] == step ? next[j] : pose[j]};
      if (!pair_step_clear(p, mi, frame[i], mj, frame[j])) return false;
    }
    return true;
  };
  // Kaiju's phobia: the sum of the inverse squared clearances to the neighbours' next poses.
  auto crowding = [&](size_t i, const JointPose& q, long step) {
    const ArmFrame fi = arm_frame(s.arms[i], q);
    double sum = 0;
    for (int k : p.pairs_of[i]) {
      const size_t j = p.other(k, i);
      const ArmFrame fj = decided[j] == step ? arm_frame(s.arms[j], next[j]) : frame[j];
      for (const EnvelopeLayer& layer : s.model.layers) {
        const double c =
            std::max(capsule_clearance(frame_capsule(fi, layer), frame_capsule(fj, layer)), 1e-6);
        sum += 1 / (c * c);
      }
    }
    return sum;
  };

  long last_progress = 0, last_motion = 0;
  d.all_home = all_at_goal(p, pose);
  d.stop_reason = d.all_home ? "converged" : "time limit";
  for (long step = 1; step <= max_steps && !d.all_home; ++step) {
    const uint64_t seed = mix(static_cast<uint64_t>(step));
    for (size_t k = order.size(); k > 1; --k) std::swap(order[k - 1], order[mix(seed ^ k) % k]);
    for (size_t i : order) {
      const Arm& arm = s.arms[i];
      const JointPose& goal = p.goal[i];
      decided[i] = step;
      next[i] = pose[i];
      const bool there = home(i), crowded = encroached(i);
      if (there && !crowded) continue;
      if (there) nudging[i] = 1;
      const auto as = joint_choices(pose[i].alpha, goal.alpha, arm.alpha, dt);
      const auto bs = joint_choices(pose[i].beta, goal.beta, arm.beta, dt);
      // Straight on first: both joints towards the goal.
      auto towards = [](const std::array<double, 3>& v, double now, double to) {
        return to < now ? v[0] : to > now ? v[2] : v[1];
      };
      const JointPose straight{towards(as, pose[i].alpha, goal.alpha),
                               towards(bs, pose[i].beta, goal.beta)};
      if (!nudging[i] && !crowded && clear(i, straight, step)) {
        next[i] = straight;
        continue;
      }
      const uint64_t draw = mix(seed ^ (static_cast<uint64_t>(i) << 20));
      const bool phobia = nudging[i] && crowded && unit(draw) < kPhobia;
      auto score = [&](const JointPose& q) {
        return phobia ? crowding(i, q, step) : goal_distance(arm, q, goal);
      };
      // The nine in an order of the draw, the best of those before the first that does not
      // clear: a positioner hemmed in wanders (kaiju's rule), which is what frees a deadlock.
      std::array<int, 9> at{0, 1, 2, 3, 4, 5, 6, 7, 8};
      for (size_t k = at.size(); k > 1; --k) std::swap(at[k - 1], at[mix(draw ^ k) % k]);
      double least = 1e300;
      for (int c : at) {
        const JointPose q{as[static_cast<size_t>(c / 3)], bs[static_cast<size_t>(c % 3)]};
        if (!(q == pose[i]) && !clear(i, q, step)) break;
        const double v = score(q);
        if (v < least) least = v, next[i] = q;
      }
    }
    bool moved = false, progressed = false;
    updated.clear();
    const std::vector<JointPose> before = pose;
    for (size_t i = 0; i < n; ++i) {
      if (next[i] == pose[i]) continue;
      moved = true;
      pose[i] = next[i];
      frame[i] = arm_frame(s.arms[i], pose[i]);
      const double g = goal_distance(s.arms[i], pose[i], p.goal[i]);
      if (g < best[i]) best[i] = g, progressed = true;
    }
    if (moved) {
      // Pairs far apart kept as a bound (the guard's `far`): a lower bound is all that apart(),
      // encroached() and the least clearance need.
      update_clearances(p, before, pose, clearance, &far, &updated);
      for (int k : updated)
        for (size_t l = 0; l < layers; ++l) {
          const size_t x = static_cast<size_t>(k) * layers + l;
          FIBERTWIN_DEMAND(clearance[x] > 0, "planner: two reference envelopes touch");
          count_least(p, pose, clearance, far, x, d.min_clearance_mm);
        }
      last_motion = step;
    }
    record_sample(tr, static_cast<double>(step) * dt, pose);
    d.steps = step;
    if (progressed) last_progress = step;
    if (stops_after(d, p, pose, step, last_progress, stall_steps)) break;
  }
  tr.keep_samples(static_cast<size_t>(last_motion) + 1);
  return d;
}

}  // namespace fibertwin
