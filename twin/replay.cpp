// Replaying a trajectory file in the twin.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <tuple>

#include "models/error.h"
#include "models/units.h"
#include "twin/twin.h"

namespace fibertwin {

void merge_events(const std::vector<ContactEvent>& events, std::vector<ContactEpisode>& contacts,
                  std::vector<ContactEpisode>& near) {
  std::map<std::tuple<int, int, int>, ContactEpisode> merged;
  for (const ContactEvent& e : events) {
    auto [it, fresh] = merged.try_emplace({e.id_a, e.id_b, e.layer});
    ContactEpisode& ep = it->second;
    if (fresh) {
      ep.id_a = e.id_a, ep.id_b = e.id_b, ep.layer = e.layer;
      ep.first_s = ep.last_s = e.t_s;
      ep.deepest = e;
      continue;
    }
    ep.first_s = std::min(ep.first_s, e.t_s);
    ep.last_s = std::max(ep.last_s, e.t_s);
    if (e.distance_mm < ep.deepest.distance_mm) ep.deepest = e;
  }
  contacts.clear();
  near.clear();
  for (const auto& [key, ep] : merged) (ep.deepest.distance_mm < 0 ? contacts : near).push_back(ep);
  auto order = [](const ContactEpisode& x, const ContactEpisode& y) {
    return std::tie(x.first_s, x.id_a, x.id_b, x.layer) <
           std::tie(y.first_s, y.id_a, y.id_b, y.layer);
  };
  std::sort(contacts.begin(), contacts.end(), order);
  std::sort(near.begin(), near.end(), order);
}

ReplayResult replay(const Scene& scene, const Trajectory& tr, const TwinOptions& options) {
  const size_t n = scene.arms.size();
  if (tr.positioners != n || tr.samples() == 0)
    throw InputError("replay: the trajectory has " + std::to_string(tr.positioners) +
                     " positioners, the scene " + std::to_string(n));
  std::vector<JointPose> start(n);
  for (size_t i = 0; i < n; ++i) start[i] = tr.pose(0, i);
  Twin twin(scene, start, options);
  ReplayResult r;
  // Each (unit, joint, kind) reported once, at its first occurrence.
  std::map<std::tuple<size_t, int, int>, bool> seen;
  auto fault = [&](size_t i, int joint, int kind, double t, double value, double limit) {
    if (!seen.emplace(std::tuple{i, joint, kind}, true).second) return;
    static const char* const kJoints[] = {"alpha", "beta", "fiber"};
    static const char* const kKinds[] = {"range", "speed", "tracking", "final fiber"};
    r.follow_faults.push_back(
        {scene.layout.positioners[i].id, kJoints[joint], kKinds[kind], t, value, limit});
  };
  constexpr double kSlack = 2 * kAngleGridRad;  // the file's angle grid, as check allows
  for (size_t i = 0; i < n; ++i) {
    const Arm& arm = scene.arms[i];
    for (size_t k = 0; k < tr.samples(); ++k) {
      const JointPose q = tr.pose(k, i);
      const JointLimits* lim[2] = {&arm.alpha, &arm.beta};
      const double v[2] = {q.alpha, q.beta};
      for (int j = 0; j < 2; ++j) {
        if (v[j] < lim[j]->min - kSlack || v[j] > lim[j]->max + kSlack)
          fault(i, j, 0, tr.times[k], v[j] * kDegPerRad,
                (v[j] < lim[j]->min ? lim[j]->min : lim[j]->max) * kDegPerRad);
        if (k == 0) continue;
        const JointPose p = tr.pose(k - 1, i);
        const double dt = tr.times[k] - tr.times[k - 1];
        const double d = std::abs(j == 0 ? q.alpha - p.alpha : q.beta - p.beta);
        if (dt > 0 && d > lim[j]->max_speed * dt + kSlack)
          fault(i, j, 1, tr.times[k], d / dt * kDegPerRad, lim[j]->max_speed * kDegPerRad);
      }
    }
  }
  // A joint's lag that moves the fiber by the positioning tolerance: alpha turns the fiber about
  // the base (lever l1 + l2), beta about the elbow (l2).
  const double tolerance = scene.model.positioning_tolerance_mm;
  std::vector<double> lag_limit(2 * n);
  for (size_t i = 0; i < n; ++i) {
    if (scene.arms[i].fixed()) {  // no fiber to move
      lag_limit[2 * i] = lag_limit[2 * i + 1] = std::numeric_limits<double>::infinity();
      continue;
    }
    lag_limit[2 * i] = tolerance / (scene.arms[i].l1 + scene.arms[i].l2);
    lag_limit[2 * i + 1] = tolerance / scene.arms[i].l2;
  }
  std::vector<ContactEvent> events;
  auto collect = [&] { events.insert(events.end(), twin.events().begin(), twin.events().end()); };
  for (size_t k = 0; k + 1 < tr.samples(); ++k) {
    if (options.progress)
      options.progress(tr.times[k] - tr.times[0], tr.times.back() - tr.times[0]);
    const double span = tr.times[k + 1] - tr.times[k];
    if (!(span > 0)) continue;
    // Split the sample interval evenly so that every sample time is hit exactly.
    const int substeps = std::max(1, static_cast<int>(std::ceil(span / options.substep_s - 1e-9)));
    const double h = span / substeps;
    for (int s = 1; s <= substeps; ++s) {
      const double f = static_cast<double>(s) / substeps;
      // The velocity that takes each joint from where it is to where the interpolated
      // trajectory is at the end of this substep: the segment velocity plus the lag.
      for (size_t i = 0; i < n; ++i) {
        const JointPose a = tr.pose(k, i), b = tr.pose(k + 1, i), q = twin.pose(i);
        const double ca = a.alpha + f * (b.alpha - a.alpha), cb = a.beta + f * (b.beta - a.beta);
        twin.command(i, (ca - q.alpha) / h, (cb - q.beta) / h);
      }
      twin.step(h);
      collect();
      ++r.substeps;
      for (size_t i = 0; i < n; ++i) {
        const JointPose a = tr.pose(k, i), b = tr.pose(k + 1, i), q = twin.pose(i);
        const double ca = a.alpha + f * (b.alpha - a.alpha), cb = a.beta + f * (b.beta - a.beta);
        const double ea = std::abs(q.alpha - ca), eb = std::abs(q.beta - cb);
        const double err = std::max(ea, eb);
        FIBERTWIN_DEMAND(std::isfinite(err), "twin: a joint angle became non-finite");
        r.max_tracking_error_rad = std::max(r.max_tracking_error_rad, err);
        if (ea > lag_limit[2 * i])
          fault(i, 0, 2, twin.time(), ea * kDegPerRad, lag_limit[2 * i] * kDegPerRad);
        if (eb > lag_limit[2 * i + 1])
          fault(i, 1, 2, twin.time(), eb * kDegPerRad, lag_limit[2 * i + 1] * kDegPerRad);
      }
    }
  }
  twin.detect_now();  // the final poses
  collect();
  r.simulated_s = twin.time();
  merge_events(events, r.contacts, r.near_contacts);
  r.final_pose.resize(n);
  r.final_error_mm.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    r.final_pose[i] = twin.pose(i);
    const double off = (fiber_position(scene.arms[i], r.final_pose[i]) -
                        fiber_position(scene.arms[i], tr.pose(tr.samples() - 1, i)))
                           .norm();
    if (off > tolerance) fault(i, 2, 3, twin.time(), off, tolerance);
    const int t = scene.target_of[i];
    if (t >= 0)
      r.final_error_mm[i] =
          (fiber_position(scene.arms[i], r.final_pose[i]) - scene.targets.targets[t].position)
              .norm();
  }
  return r;
}

}  // namespace fibertwin
