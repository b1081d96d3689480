#include "planner/planner.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "models/envelope.h"
#include "models/error.h"
#include "models/units.h"
#include "planner/internal/attraction.h"
#include "planner/internal/grid_step.h"
#include "planner/internal/guard.h"
#include "planner/internal/make_way.h"
#include "planner/internal/zones.h"
#include "planner/parallel.h"

namespace fibertwin {

const char* outcome_name(Outcome outcome) {
  switch (outcome) {
    case Outcome::kConverged:
      return "converged";
    case Outcome::kDeadlocked:
      return "deadlocked";
    case Outcome::kHeld:
      return "held";
    case Outcome::kDisabled:
      return "disabled";
    case Outcome::kUnreachable:
      return "unreachable";
    case Outcome::kInfeasible:
      return "infeasible";
  }
  return "?";
}

double fiber_error_mm(const Scene& scene, size_t i, const JointPose& pose) {
  const int t = scene.target_of[i];
  FIBERTWIN_DEMAND(t >= 0, "fiber_error_mm: a positioner without a target");
  return (fiber_position(scene.arms[i], pose) -
          scene.targets.targets[static_cast<size_t>(t)].position)
      .norm();
}

bool fiber_on_target(const Scene& scene, size_t i, const JointPose& pose) {
  return scene.target_of[i] >= 0 &&
         fiber_error_mm(scene, i, pose) <= scene.model.positioning_tolerance_mm;
}

int fibers_on_target(const Scene& scene, const Trajectory& trajectory, size_t k) {
  int count = 0;
  for (size_t i = 0; i < trajectory.positioners; ++i)
    count += fiber_on_target(scene, i, trajectory.pose(k, i));
  return count;
}

std::vector<int> fibers_on_target(const Scene& scene, const Trajectory& trajectory) {
  std::vector<int> out(trajectory.samples());
  for (size_t k = 0; k < out.size(); ++k) out[k] = fibers_on_target(scene, trajectory, k);
  return out;
}

namespace {

using PairGradient = DnfStepper::PairGradient;

// How far from its base the layer's capsule reaches at the frame's beta, for any alpha.
double layer_reach(const Arm& arm, const ArmFrame& f, const EnvelopeLayer& layer) {
  const Capsule c = frame_capsule(f, layer);
  return std::max((c.a - arm.base).norm(), (c.b - arm.base).norm()) + c.radius;
}

// `out` holds the gradients of the poses before; only the pairs with a member whose pose
// `changed` are computed again (a pair's gradient depends on its two poses only).
// `reach_of`: layer_reach of every [positioner * layers + layer] at its frame; `apart`: per pair,
// the distance of the two bases less the reach margin.
void repulsive_gradients(const Problem& p, const std::vector<ArmFrame>& frames,
                         const std::vector<double>& reach_of, const std::vector<double>& apart_of,
                         const std::vector<uint8_t>& changed, std::vector<PairGradient>& out) {
  const Scene& s = *p.scene;
  const size_t layers = p.zones.size();
  const long pairs = static_cast<long>(p.pairs.size());
  out.resize(p.pairs.size());
  parallel_for(p.params.threads, pairs, 512, [&](long k) {
    const auto [i, j] = p.pairs[k];
    if (!changed[i] && !changed[j]) return;
    out[k] = PairGradient{};
    const bool mi = p.movable(i), mj = p.movable(j);
    if (!mi && !mj) return;
    PairGradient g;
    const double apart = apart_of[k];
    const double fixed_radius = std::max(s.arms[i].fixed_radius, s.arms[j].fixed_radius);
    for (size_t l = 0; l < layers; ++l) {
      const Zone& zone = p.zones[l];
      const double singular = fixed_radius >= 0
                                  ? obstacle_singular(zone, s.model.layers[l], fixed_radius)
                                  : zone.singular;
      // With their betas as they are, the two capsules cannot meet whatever the alphas (two
      // folded arms): no repulsion, which would only slow their turns.
      if (p.params.reach_margin_mm >= 0 &&
          reach_of[i * layers + l] + reach_of[j * layers + l] < apart)
        continue;
      const double x_final = p.final_weighted[k * layers + l];
      const double di = std::min(p.avoid[i], x_final), dj = std::min(p.avoid[j], x_final);
      const double reach = std::max(di, dj);
      // Cheap test first: the gradient is only needed inside the larger zone.
      const double x2 = weighted_distance_sq(s.arms[i], frames[i], s.arms[j], frames[j], zone);
      if (x2 >= reach * reach) continue;
      const WeightedDistance w =
          weighted_distance_with_gradient(s.arms[i], frames[i], s.arms[j], frames[j], zone);
      double value = 0, slope = 0;
      if (mi) {
        repulsion(w.x2, di, singular, &value, &slope);
        g.gi[0] += slope * w.grad[0];
        g.gi[1] += slope * w.grad[1];
      }
      if (mj) {
        repulsion(w.x2, dj, singular, &value, &slope);
        g.gj[0] += slope * w.grad[2];
        g.gj[1] += slope * w.grad[3];
      }
    }
    out[k] = g;
  });
}

// One positioner's proposed next pose: eq. (8) in time-normalised joint coordinates, then the
// speed limits (scaling the whole velocity, so its direction is kept) and the hard stops.
JointPose propose(const Problem& p, size_t i, const JointPose& pose, const JointPose& goal,
                  const std::vector<PairGradient>& grads) {
  const Arm& arm = p.scene->arms[i];
  const double dt = p.params.dt_s;
  const double wa = arm.alpha.max_speed * (1 - 1e-9), wb = arm.beta.max_speed * (1 - 1e-9);
  // Attraction: reach the goal in one step if the speed allows (so it converges exactly), else
  // head straight for it in time-normalised coordinates at full speed.
  double ua = (goal.alpha - pose.alpha) / (dt * wa), ub = (goal.beta - pose.beta) / (dt * wb);
  attraction(ua, ub, p.params.beta_first);
  // Repulsion: the gradient in time-normalised coordinates τ = θ / ω_max.
  double ga = 0, gb = 0;
  for (int k : p.pairs_of[i]) {
    const PairGradient& g = grads[k];
    if (p.pairs[k].first == static_cast<int>(i))
      ga += g.gi[0], gb += g.gi[1];
    else
      ga += g.gj[0], gb += g.gj[1];
  }
  // Final approach: the repulsion fades out over the last `final_approach_s` before the goal,
  // so a neighbour's zone cannot hold a positioner a fraction of a millimetre off its target
  // (the guard still keeps the hard clearance).
  double gain = p.params.repulsion_gain;
  if (p.params.final_approach_s > 0 && p.kind[i] == GoalKind::kTarget)
    gain *= std::min(1.0, move_time(arm, pose, goal) / p.params.final_approach_s);
  ua -= gain * wa * ga;
  ub -= gain * wb * gb;
  const double norm = std::max(std::abs(ua), std::abs(ub));
  if (norm > 1) ua /= norm, ub /= norm;
  return {step_on_grid(pose.alpha, ua * wa * dt, arm.alpha, dt),
          step_on_grid(pose.beta, ub * wb * dt, arm.beta, dt)};
}

// The retracted waypoint of an escape: beta folded (the fiber nearest the base), alpha at the
// goal's, so that the last leg is a pure beta extension.
JointPose retracted(const Problem& p, size_t i, const JointPose& now) {
  const Arm& arm = p.scene->arms[i];
  const double folded = std::clamp(std::numbers::pi, arm.beta.min, arm.beta.max);
  return {p.params.escape_to_goal_alpha ? p.goal[i].alpha : now.alpha, quantize_angle(folded)};
}

}  // namespace

DnfStepper::DnfStepper(const Problem& problem) : problem_(problem) {
  const size_t n = problem.size();
  heading_ = problem.goal;
  escaping_.assign(n, 0);
  escapes_.assign(n, 0);
  yields_.assign(n, 0);
  stalled_steps_.assign(n, 0);
  best_.assign(n, 1e300);
  const Scene& s = *problem.scene;
  for (const auto& [i, j] : problem.pairs)
    apart_.push_back((s.arms[i].base - s.arms[j].base).norm() - problem.params.reach_margin_mm);
}

DnfStepper::State DnfStepper::state() const {
  return {heading_, escaping_,      escapes_,      stalled_steps_, best_,
          yields_,  escapes_total_, yields_total_, steps_};
}

void DnfStepper::restore(const State& st) {
  const size_t n = problem_.size();
  FIBERTWIN_DEMAND(st.heading.size() == n && st.escaping.size() == n && st.escapes.size() == n &&
                       st.stalled_steps.size() == n && st.best.size() == n && st.yields.size() == n,
                   "DnfStepper: a state of another problem");
  heading_ = st.heading;
  escaping_ = st.escaping;
  escapes_ = st.escapes;
  stalled_steps_ = st.stalled_steps;
  best_ = st.best;
  yields_ = st.yields;
  escapes_total_ = st.escapes_total;
  yields_total_ = st.yields_total;
  steps_ = st.steps;
  last_next_.clear();  // the caches are rebuilt from the next measured poses
  posed_.clear();
}

std::vector<JointPose> DnfStepper::step(const std::vector<JointPose>& measured,
                                        const std::vector<bool>& frozen) {
  const Problem& p = problem_;
  const size_t n = p.size();
  FIBERTWIN_DEMAND(measured.size() == n, "DnfStepper: one measured pose per positioner");
  for (const JointPose& q : measured)
    FIBERTWIN_DEMAND(std::isfinite(q.alpha) && std::isfinite(q.beta),
                     "DnfStepper: a measured angle is not finite");
  // 1. Every positioner's proposal from the measured poses only (synchronous update).
  // Frames and pair gradients carry over from the last step where the poses did not change.
  std::vector<uint8_t> changed(n, 1);
  if (posed_.size() == n)
    for (size_t i = 0; i < n; ++i) changed[i] = !(posed_[i] == measured[i]);
  const long count = static_cast<long>(n);
  frames_.resize(n);
  const size_t layers = p.zones.size();
  reach_.resize(n * layers);
  parallel_for(p.params.threads, count, 512, [&](long i) {
    if (!changed[i]) return;
    frames_[i] = arm_frame(p.scene->arms[i], measured[i]);
    for (size_t l = 0; l < layers; ++l)
      reach_[i * layers + l] = layer_reach(p.scene->arms[i], frames_[i], p.scene->model.layers[l]);
  });
  repulsive_gradients(p, frames_, reach_, apart_, changed, grads_);
  posed_ = measured;
  std::vector<JointPose> next(n);
  parallel_for(p.params.threads, count, 256, [&](long i) {
    const bool still = !p.movable(i) || (!frozen.empty() && frozen[i]);
    next[i] = still ? measured[i] : propose(p, i, measured[i], heading_[i], grads_);
  });
  // 2. The guard cuts what would come too close (the clearances are reused in open loop).
  bool same = last_next_.size() == n;
  for (size_t i = 0; i < n && same; ++i)
    same = last_next_[i].alpha == measured[i].alpha && last_next_[i].beta == measured[i].beta;
  all_updated_ = !same;
  if (!same) {
    pair_clearances(p, measured, clearance_);
    far_.assign(clearance_.size(), 0);
  }
  last_cuts_ = guard_step(p, measured, next, clearance_, &far_, &updated_);
  last_next_ = next;
  // 3. Progress; the escapes of positioners that make none, and the neighbours that make way
  // for those that have no escape left (in index order: the result is the same for any threads).
  const double dt = p.params.dt_s;
  const int escape_steps = std::max(1, static_cast<int>(std::ceil(p.params.escape_time_s / dt)));
  progressed_ = false;
  const double elapsed = static_cast<double>(++steps_) * dt;
  std::vector<size_t> asking;
  for (size_t i = 0; i < n; ++i) {
    FIBERTWIN_DEMAND(std::isfinite(next[i].alpha) && std::isfinite(next[i].beta),
                     "planner: a joint angle became non-finite");
    if (!p.movable(i)) continue;
    const Arm& arm = p.scene->arms[i];
    const double to_go = move_time(arm, next[i], heading_[i]);
    const bool arrived = next[i].alpha == heading_[i].alpha && next[i].beta == heading_[i].beta;
    if (arrived && escaping_[i] == kMakingWay) {
      // Out of the way: sit there for the escape time before heading home again.
      if (++stalled_steps_[i] < escape_steps) continue;
    } else if (arrived) {
      // Sitting at the goal is not being stuck: a push off it starts a fresh count.
      stalled_steps_[i] = 0;
      if (!escaping_[i]) {
        best_[i] = 0;
        continue;
      }
    } else if (p.params.min_pace > 0
                   ? to_go <= best_[i] - p.params.min_pace * dt * (stalled_steps_[i] + 1)
                   : to_go < best_[i] - 0.1 * dt) {  // real progress, not a creep
      best_[i] = to_go;
      stalled_steps_[i] = 0;
      progressed_ = true;
    } else {
      ++stalled_steps_[i];
    }
    if (escaping_[i] && (arrived || stalled_steps_[i] >= escape_steps)) {
      escaping_[i] = 0;
      heading_[i] = p.goal[i];
    } else if (!escaping_[i] && !arrived && p.kind[i] == GoalKind::kTarget &&
               stalled_steps_[i] >= escape_steps &&
               (!p.params.patient || elapsed >= move_time(arm, p.scene->start[i], p.goal[i]))) {
      // Stuck after the time it needs alone (a deadlock, not a detour): retract on the way
      // round, or (with no escape left, or when retracted is where it heads anyway) ask the
      // neighbour in the way to step aside.
      const JointPose round = retracted(p, i, next[i]);
      if (escapes_[i] >= p.params.max_escapes ||
          (round.alpha == heading_[i].alpha && round.beta == heading_[i].beta)) {
        stalled_steps_[i] = 0;  // ask again after another escape time
        asking.push_back(i);
        continue;
      }
      escaping_[i] = kEscaping;
      ++escapes_[i];
      ++escapes_total_;
      heading_[i] = round;
    } else {
      continue;
    }
    best_[i] = move_time(arm, next[i], heading_[i]);
    stalled_steps_[i] = 0;
    progressed_ = true;
  }
  if (asking.empty() || p.params.max_yields <= 0) return next;
  std::vector<uint8_t> may_yield(n, 0);
  for (size_t j = 0; j < n; ++j)
    // Only one that is not on its way: sitting at its goal, or stuck itself.
    may_yield[j] = p.movable(j) && (frozen.empty() || !frozen[j]) && !escaping_[j] &&
                   yields_[j] < p.params.max_yields &&
                   ((next[j].alpha == heading_[j].alpha && next[j].beta == heading_[j].beta) ||
                    stalled_steps_[j] >= escape_steps / 2);
  for (size_t i : asking) {
    if (escaping_[i]) continue;  // asked to make way itself, earlier in this loop
    const JointPose ahead = pose_ahead(p, i, next[i], heading_[i], p.params.escape_time_s);
    const int j = blocker_ahead(p, i, ahead, next, may_yield);
    if (j < 0) continue;
    const auto aside = make_way_pose(p, static_cast<size_t>(j), i, ahead, next);
    if (!aside) continue;
    heading_[j] = *aside;
    escaping_[j] = kMakingWay;
    may_yield[j] = 0;
    ++yields_[j];
    ++yields_total_;
    best_[j] = move_time(p.scene->arms[j], next[j], heading_[j]);
    stalled_steps_[j] = 0;
    progressed_ = true;
  }
  return next;
}

void classify_outcomes(const Problem& p, const std::vector<JointPose>& final_poses,
                       std::vector<Outcome>& outcome, std::vector<double>& final_error_mm) {
  const Scene& s = *p.scene;
  const size_t n = p.size();
  FIBERTWIN_DEMAND(final_poses.size() == n, "classify_outcomes: one pose per positioner");
  outcome.assign(n, Outcome::kHeld);
  final_error_mm.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (s.target_of[i] >= 0) final_error_mm[i] = fiber_error_mm(s, i, final_poses[i]);
    switch (p.kind[i]) {
      case GoalKind::kDisabled:
        outcome[i] = Outcome::kDisabled;
        break;
      case GoalKind::kUnreachable:
        outcome[i] = Outcome::kUnreachable;
        break;
      case GoalKind::kInfeasible:
        outcome[i] = Outcome::kInfeasible;
        break;
      case GoalKind::kHold:
        outcome[i] = Outcome::kHeld;
        break;
      case GoalKind::kTarget:
        outcome[i] = !p.targeted(i)                          ? Outcome::kHeld
                     : fiber_on_target(s, i, final_poses[i]) ? Outcome::kConverged
                                                             : Outcome::kDeadlocked;
        break;
    }
  }
}

}  // namespace fibertwin
