#include "planner/internal/descent.h"

#include <algorithm>
#include <cmath>

#include "models/error.h"
#include "planner/internal/guard.h"

namespace fibertwin {

bool all_at_goal(const Problem& p, const std::vector<JointPose>& pose) {
  for (size_t i = 0; i < pose.size(); ++i)
    if (p.movable(i) && !(pose[i] == p.goal[i])) return false;
  return true;
}

void record_sample(Trajectory& tr, double t, const std::vector<JointPose>& pose) {
  tr.times.push_back(t);
  const size_t at = tr.alpha.size(), n = pose.size();
  tr.alpha.resize(at + n);
  tr.beta.resize(at + n);
  for (size_t i = 0; i < n; ++i) {
    tr.alpha[at + i] = pose[i].alpha;
    tr.beta[at + i] = pose[i].beta;
  }
}

bool stops_after(Descent& d, const Problem& p, const std::vector<JointPose>& pose, long step,
                 long last_progress, long stall_steps) {
  d.all_home = all_at_goal(p, pose);
  if (d.all_home) {
    d.stop_reason = "converged";
    return true;
  }
  if (step - last_progress >= stall_steps) {
    d.stop_reason = "stalled";
    return true;
  }
  return false;
}

Descent descend(const Problem& p, const std::vector<JointPose>& from, long max_steps,
                const ProgressFn& progress) {
  const size_t n = p.size(), layers = p.scene->model.layers.size();
  const double dt = p.params.dt_s;
  const long stall_steps = std::max(1L, static_cast<long>(std::ceil(p.params.stall_time_s / dt)));
  FIBERTWIN_DEMAND(from.size() == n, "descend: one start pose per positioner");

  Descent d;
  Trajectory& tr = d.trajectory;
  tr.positioners = n;
  std::vector<JointPose> pose = from;
  auto record = [&](double t) { record_sample(tr, t, pose); };
  int sent = 0;
  for (size_t i = 0; i < n; ++i) sent += p.kind[i] == GoalKind::kTarget;
  auto home = [&](size_t i) {
    return pose[i].alpha == p.goal[i].alpha && pose[i].beta == p.goal[i].beta;
  };

  std::vector<double> clearance;
  pair_clearances(p, pose, clearance);
  d.min_clearance_mm.assign(layers, 1e300);
  auto track_clearance = [&](const std::vector<double>& c) {
    for (size_t k = 0; k < c.size(); ++k)
      d.min_clearance_mm[k % layers] = std::min(d.min_clearance_mm[k % layers], c[k]);
  };
  track_clearance(clearance);
  record(0);

  DnfStepper stepper(p);
  long last_progress = 0, last_motion = 0, last_arrival = 0;
  const long arrival_steps =
      p.params.arrival_stall_s > 0
          ? std::max(1L, static_cast<long>(std::ceil(p.params.arrival_stall_s / dt)))
          : 0;
  int most_home = 0;
  d.stop_reason = "time limit";
  d.all_home = all_at_goal(p, pose);
  if (d.all_home) d.stop_reason = "converged";
  for (long step = 1; step <= max_steps && !d.all_home; ++step) {
    const std::vector<JointPose> next = stepper.step(pose);
    d.guard_cuts += stepper.last_cuts();
    // Commit, with the always-on check that protects hardware.
    bool moved = false;
    for (size_t i = 0; i < n; ++i) {
      if (next[i].alpha != pose[i].alpha || next[i].beta != pose[i].beta) moved = true;
      pose[i] = next[i];
    }
    // The entries measured this step (the others were checked and counted before).
    const std::vector<double>& c = stepper.clearance();
    const auto check = [&](size_t k) {
      FIBERTWIN_DEMAND(c[k] > 0, "planner: two reference envelopes touch");
      count_least(p, pose, c, stepper.far(), k, d.min_clearance_mm);
    };
    if (stepper.all_updated())
      for (size_t k = 0; k < c.size(); ++k) check(k);
    else
      for (int pair : stepper.updated())
        for (size_t l = 0; l < layers; ++l) check(static_cast<size_t>(pair) * layers + l);
    record(static_cast<double>(step) * dt);
    d.steps = step;
    if (moved) last_motion = step;
    if (stepper.progressed()) last_progress = step;
    if (progress) {
      int at_goal = 0;
      for (size_t i = 0; i < n; ++i) at_goal += p.kind[i] == GoalKind::kTarget && home(i);
      progress(static_cast<double>(step) * dt, at_goal, sent);
    }
    if (stops_after(d, p, pose, step, last_progress, stall_steps)) break;
    if (arrival_steps > 0) {
      // The stragglers of a way back creep on until the cap, and what the round learns (who
      // is left short) is known long before.
      int at_home = 0;
      for (size_t i = 0; i < n; ++i) at_home += p.movable(i) && home(i);
      if (at_home > most_home) most_home = at_home, last_arrival = step;
      if (step - last_arrival >= arrival_steps) {
        d.stop_reason = "stalled";
        break;
      }
    }
  }
  d.escapes = stepper.escapes();
  d.yields = stepper.yields();
  // Trailing samples in which nothing moved carry no information: drop them.
  tr.keep_samples(static_cast<size_t>(last_motion) + 1);
  return d;
}

}  // namespace fibertwin
