#include "planner/planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "models/envelope.h"
#include "models/error.h"
#include "planner/internal/guard.h"
#include "planner/internal/zones.h"

namespace fibertwin {

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kConverged: return "converged";
    case Outcome::kDeadlocked: return "deadlocked";
    case Outcome::kHeld: return "held";
    case Outcome::kDisabled: return "disabled";
    case Outcome::kUnreachable: return "unreachable";
    case Outcome::kInfeasible: return "infeasible";
  }
  return "?";
}

bool fiber_on_target(const Scene& scene, size_t i, const JointPose& pose) {
  const int t = scene.target_of[i];
  if (t < 0) return false;
  return (fiber_position(scene.arms[i], pose) - scene.targets.targets[t].position).norm() <=
         scene.model.positioning_tolerance_mm;
}

namespace {

// Per pair, the repulsive gradient on each side: d φ_i / d(alpha_i, beta_i) and
// d φ_j / d(alpha_j, beta_j), summed over layers.
struct PairGradient {
  double gi[2] = {0, 0};
  double gj[2] = {0, 0};
};

void repulsive_gradients(const Problem& p, const std::vector<JointPose>& poses,
                         std::vector<PairGradient>& out) {
  const Scene& s = *p.scene;
  const size_t layers = p.zones.size();
  const long pairs = static_cast<long>(p.pairs.size());
  out.assign(p.pairs.size(), PairGradient{});
#pragma omp parallel for schedule(static) num_threads(p.params.threads)
  for (long k = 0; k < pairs; ++k) {
    const auto [i, j] = p.pairs[k];
    const bool mi = p.movable(i), mj = p.movable(j);
    if (!mi && !mj) continue;
    PairGradient g;
    for (size_t l = 0; l < layers; ++l) {
      const Zone& zone = p.zones[l];
      const double x_final = p.final_weighted[k * layers + l];
      const double di = std::min(p.avoid[i], x_final), dj = std::min(p.avoid[j], x_final);
      const double reach = std::max(di, dj);
      // Cheap test first: the gradient is only needed inside the larger zone.
      const double x2 = weighted_distance_sq(s.arms[i], poses[i], s.arms[j], poses[j], zone);
      if (x2 >= reach * reach) continue;
      const WeightedDistance w = weighted_distance_with_gradient(s.arms[i], poses[i], s.arms[j], poses[j], zone);
      double value = 0, slope = 0;
      if (mi) {
        repulsion(w.x2, di, zone.singular, &value, &slope);
        g.gi[0] += slope * w.grad[0];
        g.gi[1] += slope * w.grad[1];
      }
      if (mj) {
        repulsion(w.x2, dj, zone.singular, &value, &slope);
        g.gj[0] += slope * w.grad[2];
        g.gj[1] += slope * w.grad[3];
      }
    }
    out[k] = g;
  }
}

// `from` (on the file's 1e-6 degree grid) moved by `step`, truncated to the grid so that the
// speed limit holds exactly, and kept inside the hard stops.
double step_on_grid(double from, double step, const JointLimits& limits) {
  constexpr double kMicroDeg = std::numbers::pi / 180.0 * 1e-6;
  double next = quantize_angle(from + std::trunc(step / kMicroDeg) * kMicroDeg);
  if (next > limits.max) next = quantize_angle(limits.max - 0.5 * kMicroDeg);
  if (next < limits.min) next = quantize_angle(limits.min + 0.5 * kMicroDeg);
  if (next > limits.max || next < limits.min) next = from;
  return next;
}

// One positioner's proposed next pose: eq. (8) in time-normalised joint coordinates, then the
// speed limits (scaling the whole velocity, so its direction is kept) and the hard stops.
JointPose propose(const Problem& p, size_t i, const JointPose& pose, const std::vector<PairGradient>& grads) {
  const Arm& arm = p.scene->arms[i];
  const JointPose& goal = p.goal[i];
  const double dt = p.params.dt_s;
  const double wa = arm.alpha.max_speed * (1 - 1e-9), wb = arm.beta.max_speed * (1 - 1e-9);
  // Attraction: reach the goal in one step if the speed allows (so it converges exactly), else
  // head straight for it in time-normalised coordinates at full speed.
  double ua = (goal.alpha - pose.alpha) / (dt * wa), ub = (goal.beta - pose.beta) / (dt * wb);
  const double att = std::max(std::abs(ua), std::abs(ub));
  if (att > 1) ua /= att, ub /= att;
  // Repulsion: the gradient in time-normalised coordinates τ = θ / ω_max.
  double ga = 0, gb = 0;
  for (int k : p.pairs_of[i]) {
    const PairGradient& g = grads[k];
    if (p.pairs[k].first == static_cast<int>(i)) ga += g.gi[0], gb += g.gi[1];
    else ga += g.gj[0], gb += g.gj[1];
  }
  ua -= p.params.repulsion_gain * wa * ga;
  ub -= p.params.repulsion_gain * wb * gb;
  const double norm = std::max(std::abs(ua), std::abs(ub));
  if (norm > 1) ua /= norm, ub /= norm;
  return {step_on_grid(pose.alpha, ua * wa * dt, arm.alpha), step_on_grid(pose.beta, ub * wb * dt, arm.beta)};
}

// Normalised time to go: how long the positioner needs alone to reach its goal.
double time_to_go(const Problem& p, size_t i, const JointPose& pose) {
  return move_time(p.scene->arms[i], pose, p.goal[i]);
}

}  // namespace

DnfStepper::DnfStepper(const Problem& problem) : problem_(problem) {}

std::vector<JointPose> DnfStepper::step(const std::vector<JointPose>& measured, const std::vector<bool>& frozen) {
  const Problem& p = problem_;
  const size_t n = p.size();
  FIBERTWIN_DEMAND(measured.size() == n, "DnfStepper: one measured pose per positioner");
  for (const JointPose& q : measured)
    FIBERTWIN_DEMAND(std::isfinite(q.alpha) && std::isfinite(q.beta), "DnfStepper: a measured angle is not finite");
  std::vector<PairGradient> grads;
  repulsive_gradients(p, measured, grads);
  std::vector<JointPose> next(n);
  const long count = static_cast<long>(n);
#pragma omp parallel for schedule(static) num_threads(p.params.threads)
  for (long i = 0; i < count; ++i) {
    const bool still = !p.movable(i) || (!frozen.empty() && frozen[i]);
    next[i] = still ? measured[i] : propose(p, i, measured[i], grads);
  }
  pair_clearances(p, measured, clearance_);
  last_cuts_ = guard_step(p, measured, next, clearance_);
  return next;
}

PlanResult plan(const Problem& p, const ProgressFn& progress) {
  const auto clock_start = std::chrono::steady_clock::now();
  const Scene& s = *p.scene;
  const size_t n = p.size(), layers = s.model.layers.size();
  const double dt = p.params.dt_s;
  FIBERTWIN_DEMAND(dt > 0 && std::isfinite(dt), "planner: dt must be positive");
  const double max_time = p.params.max_time_s > 0 ? p.params.max_time_s : 3 * p.lower_bound_s + 20;
  const long max_steps = static_cast<long>(std::ceil(max_time / dt));
  const long stall_steps = std::max(1L, static_cast<long>(std::ceil(p.params.stall_time_s / dt)));

  PlanResult r;
  r.trajectory.positioners = n;
  std::vector<JointPose> pose(n), next(n);
  for (size_t i = 0; i < n; ++i) pose[i] = {quantize_angle(s.start[i].alpha), quantize_angle(s.start[i].beta)};
  auto record = [&](double t) {
    r.trajectory.times.push_back(t);
    for (size_t i = 0; i < n; ++i) {
      r.trajectory.alpha.push_back(pose[i].alpha);
      r.trajectory.beta.push_back(pose[i].beta);
    }
  };
  int targets = 0;
  for (size_t i = 0; i < n; ++i) targets += s.target_of[i] >= 0;
  auto count_converged = [&]() {
    int c = 0;
    for (size_t i = 0; i < n; ++i) c += fiber_on_target(s, i, pose[i]);
    return c;
  };

  std::vector<double> clearance;
  pair_clearances(p, pose, clearance);
  r.min_clearance_mm.assign(layers, 1e300);
  auto track_clearance = [&]() {
    for (size_t k = 0; k < clearance.size(); ++k)
      r.min_clearance_mm[k % layers] = std::min(r.min_clearance_mm[k % layers], clearance[k]);
  };
  track_clearance();
  record(0);
  r.converged_count.push_back(count_converged());

  std::vector<double> best(n);
  for (size_t i = 0; i < n; ++i) best[i] = time_to_go(p, i, pose[i]);
  long last_progress = 0, last_motion = 0;
  std::vector<PairGradient> grads;
  r.stop_reason = "time limit";
  for (long step = 1; step <= max_steps; ++step) {
    // 1. Every positioner's proposal from the previous poses only (synchronous update).
    repulsive_gradients(p, pose, grads);
    const long count = static_cast<long>(n);
#pragma omp parallel for schedule(static) num_threads(p.params.threads)
    for (long i = 0; i < count; ++i)
      next[i] = p.movable(i) ? propose(p, i, pose[i], grads) : pose[i];
    // 2. The guard cuts what would come too close.
    r.guard_holds += guard_step(p, pose, next, clearance);
    // 3. Commit, with the always-on checks that protect hardware.
    bool moved = false, improved = false;
    for (size_t i = 0; i < n; ++i) {
      FIBERTWIN_DEMAND(std::isfinite(next[i].alpha) && std::isfinite(next[i].beta),
                       "planner: a joint angle became non-finite");
      if (next[i].alpha != pose[i].alpha || next[i].beta != pose[i].beta) moved = true;
      pose[i] = next[i];
      const double ttg = time_to_go(p, i, pose[i]);
      if (ttg < best[i] - 0.1 * dt) {  // real progress, not a creep
        best[i] = ttg;
        improved = true;
      }
    }
    for (size_t k = 0; k < clearance.size(); ++k)
      FIBERTWIN_DEMAND(clearance[k] > 0, "planner: two reference envelopes touch");
    track_clearance();
    record(static_cast<double>(step) * dt);
    const int converged = count_converged();
    r.converged_count.push_back(converged);
    r.steps = static_cast<int>(step);
    if (moved) last_motion = step;
    if (improved) last_progress = step;
    if (progress) progress(static_cast<double>(step) * dt, converged, targets);

    bool all_home = true;
    for (size_t i = 0; i < n && all_home; ++i)
      all_home = !p.movable(i) || (pose[i].alpha == p.goal[i].alpha && pose[i].beta == p.goal[i].beta);
    if (all_home) {
      r.stop_reason = "converged";
      break;
    }
    if (step - last_progress >= stall_steps) {
      r.stop_reason = "stalled";
      break;
    }
  }
  // Trailing samples in which nothing moved carry no information: drop them.
  const size_t keep = static_cast<size_t>(last_motion) + 1;
  if (keep < r.trajectory.samples()) {
    r.trajectory.times.resize(keep);
    r.trajectory.alpha.resize(keep * n);
    r.trajectory.beta.resize(keep * n);
    r.converged_count.resize(keep);
  }
  r.makespan_s = r.trajectory.times.back();

  r.outcome.assign(n, Outcome::kHeld);
  r.final_error_mm.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const JointPose final_pose = r.trajectory.pose(r.trajectory.samples() - 1, i);
    if (s.target_of[i] >= 0)
      r.final_error_mm[i] =
          (fiber_position(s.arms[i], final_pose) - s.targets.targets[s.target_of[i]].position).norm();
    switch (p.kind[i]) {
      case GoalKind::kDisabled: r.outcome[i] = Outcome::kDisabled; break;
      case GoalKind::kUnreachable: r.outcome[i] = Outcome::kUnreachable; break;
      case GoalKind::kInfeasible: r.outcome[i] = Outcome::kInfeasible; break;
      case GoalKind::kHold: r.outcome[i] = Outcome::kHeld; break;
      case GoalKind::kTarget:
        r.outcome[i] = fiber_on_target(s, i, final_pose) ? Outcome::kConverged : Outcome::kDeadlocked;
        break;
    }
  }
  for (double& c : r.min_clearance_mm)
    if (c > 1e299) c = 0;
  r.plan_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return r;
}

}  // namespace fibertwin
