#include "planner/check.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "models/envelope.h"
#include "models/error.h"
#include "models/units.h"
#include "planner/decollide.h"
#include "planner/parallel.h"
#include "planner/planner.h"
#include "scenes/neighbours.h"

namespace fibertwin {

namespace {
constexpr double kAngleSlack = 2 * kAngleGridRad;
constexpr double kResolution = 1e-4;  // mm
constexpr double kInterest = 1.0;     // mm: clearances above are not refined further
}  // namespace

CheckResult check_trajectory(const Scene& scene, const Trajectory& tr, int threads, bool any_timing,
                             CheckGoal goal, bool separating) {
  CheckResult r;
  r.to_datum = goal == CheckGoal::kDatum;
  const size_t n = scene.arms.size(), layers = scene.model.layers.size();
  for (const EnvelopeLayer& l : scene.model.layers) r.layer_names.push_back(l.name);
  r.min_clearance_mm.assign(layers, kInterest);
  r.makespan_s = tr.times.empty() ? 0 : tr.times.back();
  if (tr.samples() == 0) return r;

  // Per positioner: start pose, ranges and speeds.
  for (size_t i = 0; i < n; ++i) {
    const Arm& arm = scene.arms[i];
    const int id = scene.layout.positioners[i].id;
    const JointPose first = tr.pose(0, i), last = tr.pose(tr.samples() - 1, i);
    auto at_start = [&](const JointPose& q) {
      return std::abs(q.alpha - scene.start[i].alpha) <= kAngleSlack &&
             std::abs(q.beta - scene.start[i].beta) <= kAngleSlack;
    };
    if (r.to_datum) {
      const bool alpha_off = std::abs(last.alpha - scene.start[i].alpha) > kAngleSlack;
      if (at_start(last))
        ++r.at_datum;
      else if (alpha_off)
        r.violations.push_back({id, "datum alpha", r.makespan_s, last.alpha, scene.start[i].alpha});
      else
        r.violations.push_back({id, "datum beta", r.makespan_s, last.beta, scene.start[i].beta});
    } else if (!at_start(first)) {
      r.violations.push_back({id, "start pose", 0, first.alpha, scene.start[i].alpha});
    }
    for (size_t k = 0; k < tr.samples(); ++k) {
      const JointPose q = tr.pose(k, i);
      if (q.alpha < arm.alpha.min - kAngleSlack || q.alpha > arm.alpha.max + kAngleSlack)
        r.violations.push_back({id, "alpha range", tr.times[k], q.alpha,
                                q.alpha < arm.alpha.min ? arm.alpha.min : arm.alpha.max});
      if (q.beta < arm.beta.min - kAngleSlack || q.beta > arm.beta.max + kAngleSlack)
        r.violations.push_back({id, "beta range", tr.times[k], q.beta,
                                q.beta < arm.beta.min ? arm.beta.min : arm.beta.max});
      if (k == 0) {
        if (in_keep_out(arm, q))
          r.violations.push_back({id, "keep-out", tr.times[k], q.beta, arm.keep_out->beta_min});
        continue;
      }
      const JointPose p = tr.pose(k - 1, i);
      if (!keep_out_clear(arm, p, q))
        r.violations.push_back({id, "keep-out", tr.times[k], q.beta, arm.keep_out->beta_min});
      const double dt = tr.times[k] - tr.times[k - 1];
      if (!scene.layout.positioners[i].enabled && (q.alpha != p.alpha || q.beta != p.beta))
        r.violations.push_back({id, "disabled positioner moves", tr.times[k], 0, 0});
      if (std::abs(q.alpha - p.alpha) > arm.alpha.max_speed * dt + kAngleSlack)
        r.violations.push_back({id, "alpha speed", tr.times[k], std::abs(q.alpha - p.alpha) / dt,
                                arm.alpha.max_speed});
      if (std::abs(q.beta - p.beta) > arm.beta.max_speed * dt + kAngleSlack)
        r.violations.push_back(
            {id, "beta speed", tr.times[k], std::abs(q.beta - p.beta) / dt, arm.beta.max_speed});
    }
    if (scene.target_of[i] >= 0 && !r.to_datum) {
      ++r.targets;
      if (fiber_on_target(scene, i, tr.pose(tr.samples() - 1, i)))
        ++r.converged;
      else
        r.unconverged_ids.push_back(id);
    }
  }

  // Per neighbour pair and layer: the swept minimum over every interval.
  const auto pairs = neighbour_pairs(scene.arms, scene.model);
  struct PairResult {
    double min = kInterest;
    double t = 0;
    bool certified = true;
    double uncertified_t = 0;
    bool apart = true;
    double skew_t = 0, skew_clearance = 0;
    bool deeper = false, still_touching = false;  // with `separating`
    double deeper_t = 0, deeper_clearance = 0, end_clearance = 0;
  };
  std::vector<PairResult> result(pairs.size() * layers);
  const long count = static_cast<long>(pairs.size());
  parallel_for(threads, count, 16, [&](long k) {
    const auto [i, j] = pairs[k];
    for (size_t l = 0; l < layers; ++l) {
      const EnvelopeLayer& layer = scene.model.layers[l];
      PairResult& out = result[k * layers + l];
      const size_t a = i, b = j;  // a lambda cannot capture structured bindings in clang 14
      auto clearance_at = [&](size_t sample) {
        return capsule_clearance(layer_capsule(scene.arms[a], layer, tr.pose(sample, a)),
                                 layer_capsule(scene.arms[b], layer, tr.pose(sample, b)));
      };
      // A pair touching at the start of a separating move (decollide) may only come apart:
      // never deeper than at the start until a sample finds it apart, then as any pair.
      const double start = separating ? clearance_at(0) : 0;
      bool coming_apart = start < 0;
      const double floor = start - kSeparatingSlackMm - kResolution;
      for (size_t s = 0; s + 1 < std::max<size_t>(tr.samples(), 2); ++s) {
        const size_t e = std::min(s + 1, tr.samples() - 1);
        const Motion mi{&scene.arms[i], tr.pose(s, i), tr.pose(e, i)};
        const Motion mj{&scene.arms[j], tr.pose(s, j), tr.pose(e, j)};
        // Skip intervals that provably stay above the interest level.
        const double c0 = capsule_clearance(layer_capsule(*mi.arm, layer, mi.from),
                                            layer_capsule(*mj.arm, layer, mj.from));
        const double reach = pair_sweep_bound(mi, mj, layer);
        coming_apart = coming_apart && c0 < 0;
        if (coming_apart) {
          if (c0 - reach >= floor) continue;
          const SweptClearance c = swept_min_clearance(mi, mj, layer, kResolution);
          const double least = c.complete ? c.value : c.lower;
          if (least < floor && !out.deeper) {
            out.deeper = true;
            out.deeper_t = tr.times[s] + c.at * (tr.times[e] - tr.times[s]);
            out.deeper_clearance = least;
          }
          continue;
        }
        if (any_timing && out.apart && c0 - reach < 0 && !swept_apart(mi, mj, layer, 0.0)) {
          out.apart = false;
          out.skew_t = tr.times[s];
          const auto skew = [&](const JointPose& pi, const JointPose& pj) {
            return capsule_clearance(layer_capsule(*mi.arm, layer, pi),
                                     layer_capsule(*mj.arm, layer, pj));
          };
          out.skew_clearance = std::min(skew(mi.from, mj.to), skew(mi.to, mj.from));
        }
        if (c0 - reach >= out.min) continue;
        const SweptClearance c = swept_min_clearance(mi, mj, layer, kResolution);
        // A move too large to resolve (turns within one interval) counts at its lower bound:
        // what cannot be proved clear is not clear. One whose lower bound is above zero is
        // proved clear, only its minimum is not resolved (a long near-tangent pass in a long
        // sample interval): it counts at that bound.
        const double least = c.complete ? c.value : c.lower;
        if (!c.complete && least <= 0 && out.certified) {
          out.certified = false;
          out.uncertified_t = tr.times[s];
        }
        if (least < out.min) {
          out.min = least;
          out.t = tr.times[s] + c.at * (tr.times[e] - tr.times[s]);
        }
      }
      if (coming_apart && (out.end_clearance = clearance_at(tr.samples() - 1)) < 0)
        out.still_touching = true;
    }
  });
  for (size_t k = 0; k < pairs.size(); ++k)
    for (size_t l = 0; l < layers; ++l) {
      const PairResult& pr = result[k * layers + l];
      r.min_clearance_mm[l] = std::min(r.min_clearance_mm[l], pr.min);
      if (pr.min < 0)
        r.collisions.push_back({scene.layout.positioners[pairs[k].first].id,
                                scene.layout.positioners[pairs[k].second].id, r.layer_names[l],
                                pr.t, pr.min});
      if (pr.deeper)
        r.collisions.push_back({scene.layout.positioners[pairs[k].first].id,
                                scene.layout.positioners[pairs[k].second].id, r.layer_names[l],
                                pr.deeper_t, pr.deeper_clearance});
      if (pr.still_touching)
        r.violations.push_back({scene.layout.positioners[pairs[k].first].id,
                                "still touching " +
                                    std::to_string(scene.layout.positioners[pairs[k].second].id) +
                                    " on " + r.layer_names[l] + " at the end",
                                r.makespan_s, pr.end_clearance, 0});
      if (!pr.apart)
        r.timing_collisions.push_back({scene.layout.positioners[pairs[k].first].id,
                                       scene.layout.positioners[pairs[k].second].id,
                                       r.layer_names[l], pr.skew_t, pr.skew_clearance});
      if (!pr.certified)
        r.violations.push_back({scene.layout.positioners[pairs[k].first].id,
                                "sweep too large to verify against " +
                                    std::to_string(scene.layout.positioners[pairs[k].second].id) +
                                    " on " + r.layer_names[l],
                                pr.uncertified_t, pr.min, 0});
    }
  return r;
}

std::string first_problem(const CheckResult& c) {
  if (!c.collisions.empty())
    return "positioners " + std::to_string(c.collisions[0].id_a) + " and " +
           std::to_string(c.collisions[0].id_b) + " collide at " +
           std::to_string(c.collisions[0].t_s) + " s";
  if (!c.violations.empty())
    return "positioner " + std::to_string(c.violations[0].id) + ": " + c.violations[0].what +
           " at " + std::to_string(c.violations[0].t_s) + " s";
  return "";
}

void require_passes_check(const Scene& scene, const Trajectory& plan, int threads,
                          const std::string& origin) {
  const CheckResult c = check_trajectory(scene, plan, threads);
  if (!c.collisions.empty() || !c.violations.empty())
    throw InputError(origin, 0,
                     "the plan fails check (" + first_problem(c) +
                         "; fibertwin check --traj lists all); nothing written",
                     ExitCode::kCollision);
}

}  // namespace fibertwin
