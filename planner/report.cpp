#include "planner/report.h"

#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

#include "models/bodies.h"
#include "models/error.h"
#include "models/units.h"
#include "planner/param_table.h"

namespace fibertwin {

namespace {
using nlohmann::ordered_json;

// Rounds for the report so that it is stable text. A non-finite number is a bug upstream (the
// planner demands finite states), so it stops the run rather than printing a made-up 0.
double rounded(double v, double scale = 1e6) {
  FIBERTWIN_DEMAND(std::isfinite(v), "report: a non-finite number would be written");
  return std::round(v * scale) / scale;
}
}  // namespace

std::string plan_report_json(const Problem& p, const PlanResult& r, const DriveResult* drive) {
  const Scene& s = *p.scene;
  const size_t n = s.arms.size();
  ordered_json j;
  int targets = 0, converged = 0, feasible = 0, converged_feasible = 0;
  ordered_json converged_ids = ordered_json::array(), unconverged_ids = ordered_json::array(),
               deadlocked = ordered_json::array(), infeasible = ordered_json::array(),
               unreachable = ordered_json::array();
  for (size_t i = 0; i < n; ++i) {
    const int id = s.layout.positioners[i].id;
    if (s.target_of[i] < 0) continue;
    ++targets;
    const bool ok = r.outcome[i] == Outcome::kConverged;
    converged += ok;
    if (p.kind[i] == GoalKind::kTarget) {
      ++feasible;
      converged_feasible += ok;
    }
    (ok ? converged_ids : unconverged_ids).push_back(id);
    if (r.outcome[i] == Outcome::kDeadlocked)
      deadlocked.push_back({{"id", id}, {"error_mm", rounded(r.final_error_mm[i])}});
    if (r.outcome[i] == Outcome::kInfeasible)
      infeasible.push_back({{"id", id}, {"neighbour", p.blocked_by[i]}});
    if (r.outcome[i] == Outcome::kUnreachable) unreachable.push_back(id);
  }
  j["positioners"] = n;
  j["targets"] = targets;
  j["feasible_targets"] = feasible;
  j["converged"] = converged;
  j["converged_fraction"] = targets ? rounded(static_cast<double>(converged) / targets) : 0.0;
  j["converged_feasible_fraction"] =
      feasible ? rounded(static_cast<double>(converged_feasible) / feasible) : 0.0;
  j["converged_ids"] = converged_ids;
  j["unconverged_ids"] = unconverged_ids;
  // Why each is short: kind, the neighbours in its way and since when (diagnose.h).
  for (const Deadlock& d : r.deadlocks)
    for (auto& entry : deadlocked)
      if (entry["id"] == s.layout.positioners[d.index].id) {
        entry["kind"] = d.kind;
        entry["blockers"] = d.blockers;
        entry["since_s"] = rounded(d.since_s);
      }
  j["deadlocked"] = deadlocked;
  j["infeasible"] = infeasible;
  j["unreachable"] = unreachable;
  // Units without a target given a place out of a neighbour's way (problem.h), and that place.
  ordered_json parked = ordered_json::array();
  for (size_t i = 0; i < n; ++i)
    if (!p.parked.empty() && p.parked[i])
      parked.push_back({{"id", s.layout.positioners[i].id},
                        {"alpha_deg", rounded(p.goal[i].alpha * 180 / std::numbers::pi)},
                        {"beta_deg", rounded(p.goal[i].beta * 180 / std::numbers::pi)}});
  j["parked"] = parked;
  j["makespan_s"] = rounded(r.makespan_s);
  j["lower_bound_s"] = rounded(p.lower_bound_s);
  j["makespan_ratio"] = p.lower_bound_s > 0 ? rounded(r.makespan_s / p.lower_bound_s) : 0.0;
  ordered_json clearance;
  for (size_t l = 0; l < s.model.layers.size(); ++l)
    clearance[s.model.layers[l].name] = rounded(r.min_clearance_mm[l]);
  j["min_clearance_mm"] = clearance;
  j["steps"] = r.steps;
  j["samples"] = r.trajectory.samples();
  j["stop_reason"] = r.stop_reason;
  j["guard_cuts"] = r.guard_holds;
  j["escapes"] = r.escapes;
  j["yields"] = r.yields;
  j["reverse_rounds_run"] = r.reverse_rounds;
  j["reverse_dropped"] = r.reverse_dropped;
  j["approached"] = r.approached;
  j["parity_retries"] = r.parity_retries;
  j["finished"] = r.finished;
  j["stepped_aside"] = r.stepped_aside;
  j["folded_aside"] = r.folded_aside;
  j["compacted_s"] = r.compacted_s;
  j["strategy_used"] = r.strategy_used;
  j["parity_flips"] = p.parity_flips;
  j["plan_seconds"] = rounded(r.plan_seconds, 1e4);
  j["threads"] = p.params.threads;
  j["scene"] = s.name;
  j["model"] = s.model.name;
  // What check proves this plan clear of is the envelope: bodies outside it are not covered.
  j["bodies_outside_envelope"] = bodies_outside_envelope(s.model);
  const PlannerParams& q = p.params;
  ordered_json parameters;
  for (const ParamEntry& e : planner_param_table()) {
    const double v = planner_param_value(q, e);
    if (std::holds_alternative<bool PlannerParams::*>(e.member))
      parameters[e.name] = v != 0;
    else if (std::holds_alternative<int PlannerParams::*>(e.member))
      parameters[e.name] = static_cast<int>(v);
    else
      parameters[e.name] = v;
  }
  j["parameters"] = parameters;
  if (drive)
    j["drive"] = {{"rules", s.model.drive->name},
                  {"segment_s", s.model.drive->segment_s},
                  {"segments", drive->trajectory.samples() - 1},
                  {"landed", drive->landed},
                  {"legs", drive->legs},
                  {"followed", drive->followed},
                  {"short_ids", drive->short_ids},
                  {"planned_makespan_s", rounded(drive->planned_makespan_s)},
                  {"max_deviation_mm", rounded(drive->max_deviation_mm)},
                  {"mean_deviation_mm", rounded(drive->mean_deviation_mm)},
                  {"guard_stops", drive->guard_stops}};
  ordered_json zones = ordered_json::array();
  for (size_t l = 0; l < p.zones.size(); ++l)
    zones.push_back({{"layer", s.model.layers[l].name},
                     {"center_s_mm", rounded(p.zones[l].center_s_mm)},
                     {"semi_major_mm", rounded(p.zones[l].semi_major_mm)},
                     {"semi_minor_mm", rounded(p.zones[l].semi_minor_mm)},
                     {"singular", rounded(p.zones[l].singular)}});
  j["zones"] = zones;
  ordered_json curve = ordered_json::array();
  FIBERTWIN_DEMAND(r.converged_count.size() <= r.trajectory.samples(),
                   "plan report: a convergence count for a sample the move does not have");
  for (size_t k = 0; k < r.converged_count.size(); ++k)
    curve.push_back({rounded(r.trajectory.times[k]), r.converged_count[k]});
  j["converged_vs_time"] = curve;
  ordered_json skipped = ordered_json::array();
  for (const Skipped& k : s.skipped)
    skipped.push_back({{"id", k.id}, {"what", k.what}, {"reason", k.reason}, {"where", k.where}});
  j["skipped"] = skipped;
  return j.dump(2) + "\n";
}

std::string check_report_json(const Scene& s, const CheckResult& r,
                              const std::vector<WaveformViolation>* motor) {
  ordered_json j;
  j["ok"] = r.ok() && (!motor || motor->empty());
  if (r.to_datum) {
    j["to_datum"] = true;
    j["at_datum"] = r.at_datum;
  }
  j["targets"] = r.targets;
  j["converged"] = r.converged;
  j["unconverged_ids"] = r.unconverged_ids;
  j["makespan_s"] = rounded(r.makespan_s);
  ordered_json clearance;
  for (size_t l = 0; l < r.layer_names.size(); ++l)
    clearance[r.layer_names[l]] = rounded(r.min_clearance_mm[l]);
  j["min_clearance_mm"] = clearance;
  ordered_json collisions = ordered_json::array();
  for (const auto& c : r.collisions)
    collisions.push_back({{"ids", {c.id_a, c.id_b}},
                          {"layer", c.layer},
                          {"t_s", rounded(c.t_s)},
                          {"clearance_mm", rounded(c.clearance_mm)}});
  j["collisions"] = collisions;
  ordered_json timing = ordered_json::array();
  for (const auto& c : r.timing_collisions)
    timing.push_back({{"ids", {c.id_a, c.id_b}},
                      {"layer", c.layer},
                      {"t_s", rounded(c.t_s)},
                      {"skew_clearance_mm", rounded(c.clearance_mm)}});
  j["timing_collisions"] = timing;
  ordered_json violations = ordered_json::array();
  for (const auto& v : r.violations) {
    const bool angle = v.what.find("speed") != std::string::npos ||
                       v.what.find("range") != std::string::npos || v.what == "start pose" ||
                       v.what.rfind("datum", 0) == 0;
    violations.push_back({{"id", v.id},
                          {"what", v.what},
                          {"t_s", rounded(v.t_s)},
                          {"value", rounded(angle ? v.value * kDegPerRad : v.value)},
                          {"limit", rounded(angle ? v.limit * kDegPerRad : v.limit)}});
  }
  j["violations"] = violations;
  if (motor) {
    ordered_json m = ordered_json::array();
    for (const WaveformViolation& v : *motor)
      m.push_back({{"id", v.id},
                   {"joint", v.joint == 0 ? "alpha" : "beta"},
                   {"segment", v.segment},
                   {"t_s", rounded(v.t_s)},
                   {"rule", v.rule},
                   {"value", rounded(v.value)},
                   {"limit", rounded(v.limit)}});
    j["motor_rules"] = s.model.drive ? s.model.drive->name : "";
    j["motor_violations"] = m;
  }
  j["model"] = s.model.name;
  return j.dump(2) + "\n";
}

std::string decollide_report_json(const Scene& s, const DecollideResult& r) {
  ordered_json j;
  j["separated"] = r.separated();
  j["positioners"] = s.arms.size();
  j["makespan_s"] = rounded(r.trajectory.times.back());
  auto pairs = [](const std::vector<DecollideResult::Pair>& list) {
    ordered_json out = ordered_json::array();
    for (const auto& p : list)
      out.push_back({{"ids", {p.id_a, p.id_b}},
                     {"start_clearance_mm", rounded(p.start_clearance_mm)},
                     {"final_clearance_mm", rounded(p.final_clearance_mm)}});
    return out;
  };
  j["touching"] = pairs(r.touching);
  j["remaining"] = pairs(r.remaining);
  ordered_json moved = ordered_json::array();
  for (const auto& m : r.moved)
    moved.push_back(
        {{"id", m.id}, {"alpha_deg", rounded(m.alpha_deg)}, {"beta_deg", rounded(m.beta_deg)}});
  j["moved"] = moved;
  j["model"] = s.model.name;
  return j.dump(2) + "\n";
}

}  // namespace fibertwin
