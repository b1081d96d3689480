// Replaying a trajectory file in the twin.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <tuple>

#include "models/envelope.h"
#include "models/error.h"
#include "models/units.h"
#include "scenes/neighbours.h"
#include "twin/twin.h"

namespace fibertwin {

void merge_events(const std::vector<ContactEvent>& events, std::vector<ContactEpisode>& contacts,
                  std::vector<ContactEpisode>& near) {
  std::map<std::tuple<int, int, int, int, int>, ContactEpisode> merged;
  for (const ContactEvent& e : events) {
    auto [it, fresh] = merged.try_emplace({e.id_a, e.id_b, e.layer, e.link_a, e.link_b});
    ContactEpisode& ep = it->second;
    if (fresh) {
      ep.id_a = e.id_a, ep.id_b = e.id_b, ep.layer = e.layer;
      ep.link_a = e.link_a, ep.link_b = e.link_b;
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
    return std::tie(x.first_s, x.id_a, x.id_b, x.layer, x.link_a, x.link_b) <
           std::tie(y.first_s, y.id_a, y.id_b, y.layer, y.link_a, y.link_b);
  };
  std::sort(contacts.begin(), contacts.end(), order);
  std::sort(near.begin(), near.end(), order);
}

std::string contact_surfaces(const Model& model, const ContactEpisode& episode) {
  if (episode.layer >= 0) return model.layers[static_cast<size_t>(episode.layer)].name;
  const auto name = [&](int link) -> std::string {
    return link >= 0 && static_cast<size_t>(link) < model.bodies.size()
               ? model.bodies[static_cast<size_t>(link)].name
               : "obstacle";
  };
  return name(episode.link_a) + "/" + name(episode.link_b);
}

const ContactEpisode* closest_episode(const ReplayResult& r) {
  const ContactEpisode* least = nullptr;
  for (const auto* list : {&r.contacts, &r.near_contacts})
    for (const ContactEpisode& ep : *list)
      if (!least || ep.deepest.distance_mm < least->deepest.distance_mm) least = &ep;
  return least;
}

namespace {

// The margins of every neighbour pair of the built arms at one sample: the planned clearance
// from the trajectory's poses on the planned arms, the built one from the measured poses (the
// frames once per unit, not once per pair: a unit has up to 18 neighbours).
class MarginTracker {
 public:
  MarginTracker(const Scene& planned, const Scene& built)
      : planned_(planned), built_(built), pairs_(neighbour_pairs(built.arms, built.model)) {
    margins_.resize(pairs_.size());
    for (size_t k = 0; k < pairs_.size(); ++k) {
      PairMargin& m = margins_[k];
      m.id_a = planned.layout.positioners[static_cast<size_t>(pairs_[k].first)].id;
      m.id_b = planned.layout.positioners[static_cast<size_t>(pairs_[k].second)].id;
      if (m.id_a > m.id_b) std::swap(m.id_a, m.id_b);
      m.min_clearance_mm = m.planned_min_clearance_mm = std::numeric_limits<double>::infinity();
    }
    planned_frames_.resize(planned.arms.size());
    built_frames_.resize(planned.arms.size());
  }
  void sample(const Trajectory& tr, size_t k, const Twin& twin) {
    for (size_t i = 0; i < planned_.arms.size(); ++i) {
      planned_frames_[i] = arm_frame(planned_.arms[i], tr.pose(k, i));
      built_frames_[i] = arm_frame(built_.arms[i], twin.pose(i));
    }
    const std::vector<EnvelopeLayer>& layers = planned_.model.layers;
    for (size_t p = 0; p < pairs_.size(); ++p) {
      const size_t i = static_cast<size_t>(pairs_[p].first),
                   j = static_cast<size_t>(pairs_[p].second);
      double planned = std::numeric_limits<double>::infinity(), built = planned;
      for (const EnvelopeLayer& layer : layers) {
        planned = std::min(planned, capsule_clearance(frame_capsule(planned_frames_[i], layer),
                                                      frame_capsule(planned_frames_[j], layer)));
        built = std::min(built, capsule_clearance(frame_capsule(built_frames_[i], layer),
                                                  frame_capsule(built_frames_[j], layer)));
      }
      PairMargin& m = margins_[p];
      m.planned_min_clearance_mm = std::min(m.planned_min_clearance_mm, planned);
      m.min_clearance_mm = std::min(m.min_clearance_mm, built);
      if (planned < kTightMm) m.max_loss_mm = std::max(m.max_loss_mm, planned - built);
    }
  }
  std::vector<PairMargin> take() { return std::move(margins_); }

 private:
  const Scene& planned_;
  const Scene& built_;
  std::vector<std::pair<int, int>> pairs_;
  std::vector<PairMargin> margins_;
  std::vector<ArmFrame> planned_frames_, built_frames_;
};

}  // namespace

BuildSummary summarise_build(const ReplayResult& r, double tolerance_mm) {
  BuildSummary b;
  if (r.margins.empty()) return b;
  b.min_clearance_mm = b.planned_min_clearance_mm = std::numeric_limits<double>::infinity();
  for (const PairMargin& m : r.margins) {
    b.min_clearance_mm = std::min(b.min_clearance_mm, m.min_clearance_mm);
    b.planned_min_clearance_mm = std::min(b.planned_min_clearance_mm, m.planned_min_clearance_mm);
    b.max_loss_mm = std::max(b.max_loss_mm, m.max_loss_mm);
  }
  for (double f : r.fiber_offset_mm) {
    b.max_fiber_offset_mm = std::max(b.max_fiber_offset_mm, f);
    b.fibers_beyond_tolerance += f > tolerance_mm;
  }
  return b;
}

ReplayResult replay(const Scene& scene, const Trajectory& tr, const TwinOptions& options) {
  return replay(scene, tr, options, nominal_build(scene));
}

ReplayResult replay(const Scene& scene, const Trajectory& tr, const TwinOptions& options,
                    const Build& build) {
  const size_t n = scene.arms.size();
  if (tr.positioners != n || tr.samples() == 0)
    throw InputError("replay: the trajectory has " + std::to_string(tr.positioners) +
                     " positioners, the scene " + std::to_string(n));
  FIBERTWIN_DEMAND(build.units.size() == n, "replay: one build per unit");
  const bool as_built = !build.nominal();
  Scene built = scene;
  if (as_built) built.arms = built_arms(scene, build);
  // Each joint's output: where the play leaves it, given where the motor is commanded (the
  // output follows only once the motor has taken up the play), then the zero error on top.
  std::vector<double> output(2 * n);
  auto target = [&](size_t i, int joint, double command) {
    const UnitBuild& u = build.units[i];
    const double half = 0.5 * (joint == 0 ? u.alpha_backlash : u.beta_backlash);
    double& o = output[2 * i + static_cast<size_t>(joint)];
    o = std::clamp(o, command - half, command + half);
    return o + (joint == 0 ? u.alpha_offset : u.beta_offset);
  };
  std::vector<JointPose> start(n);
  for (size_t i = 0; i < n; ++i) {
    const JointPose q = tr.pose(0, i);
    output[2 * i] = q.alpha, output[2 * i + 1] = q.beta;  // the play centred at the start
    start[i] = {target(i, 0, q.alpha), target(i, 1, q.beta)};
  }
  Twin twin(built, start, options);
  // Ideal drives are commanded each substep from where the joint is to where it should be. A
  // drive with a response gets, as a servo would, the move's velocity plus the error made up
  // over `servo_s` (twice its slower time constant, at least two substeps): a gain of one
  // substep would make it overshoot and ring against its acceleration limit.
  const bool dynamic = options.dynamics.has_value();
  const double servo_s =
      dynamic ? 2 * std::max({options.substep_s, options.dynamics->alpha.time_constant_s,
                              options.dynamics->beta.time_constant_s})
              : 0;
  std::vector<JointPose> aim = start;  // where each joint should be at the end of the substep
  // On the bodies, the envelope's clearance at the same poses is reported beside the bodies'.
  std::optional<MarginTracker> margins;
  if (as_built || options.bodies) {
    margins.emplace(scene, built);
    margins->sample(tr, 0, twin);
  }
  ReplayResult r;
  if (dynamic) r.max_lag_rad.assign(n, 0);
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
        const JointPose was = aim[i];
        aim[i] = {target(i, 0, a.alpha + f * (b.alpha - a.alpha)),
                  target(i, 1, a.beta + f * (b.beta - a.beta))};
        if (dynamic)
          twin.command(i, (aim[i].alpha - was.alpha) / h + (was.alpha - q.alpha) / servo_s,
                       (aim[i].beta - was.beta) / h + (was.beta - q.beta) / servo_s);
        else
          twin.command(i, (aim[i].alpha - q.alpha) / h, (aim[i].beta - q.beta) / h);
      }
      twin.step(h);
      collect();
      ++r.substeps;
      for (size_t i = 0; i < n; ++i) {
        const JointPose q = twin.pose(i);
        const double ea = std::abs(q.alpha - aim[i].alpha), eb = std::abs(q.beta - aim[i].beta);
        const double err = std::max(ea, eb);
        FIBERTWIN_DEMAND(std::isfinite(err), "twin: a joint angle became non-finite");
        r.max_tracking_error_rad = std::max(r.max_tracking_error_rad, err);
        if (dynamic) {
          // A lag on the way is the drive's nature: it counts where it makes a contact, or
          // where the fiber does not end where it should.
          r.max_lag_rad[i] = std::max(r.max_lag_rad[i], err);
          continue;
        }
        if (ea > lag_limit[2 * i])
          fault(i, 0, 2, twin.time(), ea * kDegPerRad, lag_limit[2 * i] * kDegPerRad);
        if (eb > lag_limit[2 * i + 1])
          fault(i, 1, 2, twin.time(), eb * kDegPerRad, lag_limit[2 * i + 1] * kDegPerRad);
      }
    }
    if (margins) margins->sample(tr, k + 1, twin);
  }
  if (dynamic) {
    // The move ends when the drives have made up their lag: held at the last sample's angles
    // until every joint is within a hundredth of its lag limit, for at most kSettleS.
    constexpr double kSettleS = 1.0;
    const double h = options.substep_s;
    for (double t = 0; t < kSettleS; t += h) {
      bool settled = true;
      for (size_t i = 0; i < n; ++i) {
        const JointPose q = twin.pose(i);
        settled = settled && std::abs(q.alpha - aim[i].alpha) < 0.01 * lag_limit[2 * i] &&
                  std::abs(q.beta - aim[i].beta) < 0.01 * lag_limit[2 * i + 1];
        twin.command(i, (aim[i].alpha - q.alpha) / servo_s, (aim[i].beta - q.beta) / servo_s);
      }
      if (settled) break;
      twin.step(h);
      collect();
      ++r.substeps;
    }
  }
  twin.detect_now();  // the final poses
  collect();
  r.simulated_s = twin.time();
  merge_events(events, r.contacts, r.near_contacts);
  r.final_pose.resize(n);
  r.final_error_mm.assign(n, 0);
  if (as_built) r.fiber_offset_mm.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    r.final_pose[i] = twin.pose(i);
    const JointPose last = tr.pose(tr.samples() - 1, i);
    // Where the unit should have ended as built (its play and zero as they were at the end).
    const JointPose aimed{output[2 * i] + build.units[i].alpha_offset,
                          output[2 * i + 1] + build.units[i].beta_offset};
    const Vec2 fiber = fiber_position(built.arms[i], r.final_pose[i]);
    const double off = (fiber - fiber_position(built.arms[i], aimed)).norm();
    if (off > tolerance) fault(i, 2, 3, twin.time(), off, tolerance);
    if (as_built) r.fiber_offset_mm[i] = (fiber - fiber_position(scene.arms[i], last)).norm();
    const int t = scene.target_of[i];
    if (t >= 0) r.final_error_mm[i] = (fiber - scene.targets.targets[t].position).norm();
  }
  if (margins) {
    std::vector<PairMargin> pairs = margins->take();
    r.envelope_min_clearance_mm = std::numeric_limits<double>::infinity();
    for (const PairMargin& m : pairs)
      r.envelope_min_clearance_mm = std::min(r.envelope_min_clearance_mm, m.min_clearance_mm);
    if (as_built) r.margins = std::move(pairs);
  }
  return r;
}

}  // namespace fibertwin
