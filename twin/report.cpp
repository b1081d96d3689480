#include "twin/report.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "models/units.h"
#include "twin/internal/fault_fields.h"

namespace fibertwin {

namespace {

using Json = nlohmann::json;

// The tightest neighbour pairs of an as-built replay, the least clearance first: at most `count`.
std::vector<PairMargin> tightest_pairs(const ReplayResult& r, size_t count) {
  std::vector<PairMargin> out = r.margins;
  std::stable_sort(out.begin(), out.end(), [](const PairMargin& a, const PairMargin& b) {
    return a.min_clearance_mm < b.min_clearance_mm;
  });
  if (out.size() > count) out.resize(count);
  return out;
}

Json episode_json(const Scene& scene, const ContactEpisode& ep, bool contact) {
  Json j = {{"id_a", ep.id_a},
            {"id_b", ep.id_b},
            {ep.layer >= 0 ? "layer" : "links", contact_surfaces(scene.model, ep)},
            {"first_s", ep.first_s},
            {"last_s", ep.last_s},
            {"t_s", ep.deepest.t_s},
            {"point_mm", {ep.deepest.x_mm, ep.deepest.y_mm, ep.deepest.z_mm}}};
  if (contact)
    j["penetration_mm"] = -ep.deepest.distance_mm;
  else
    j["min_distance_mm"] = ep.deepest.distance_mm;
  return j;
}

void add_episodes(Json& j, const Scene& scene, const std::vector<ContactEpisode>& contacts,
                  const std::vector<ContactEpisode>& near) {
  j["contacts"] = Json::array();
  for (const auto& ep : contacts) j["contacts"].push_back(episode_json(scene, ep, true));
  j["near_contacts"] = Json::array();
  for (const auto& ep : near) j["near_contacts"].push_back(episode_json(scene, ep, false));
}

// What became of one fault, in words, for a reader of the report.
std::string what_happened(const FaultReport& f) {
  const Fault& fault = f.fault;
  std::string what;
  switch (fault.kind) {
    case Fault::Kind::kStuck:
      if (!f.detected)
        return "stuck, never detected (the joint was not commanded to move after the fault); " +
               std::string(outcome_name(f.outcome));
      what = "stuck from " + std::to_string(fault.t_s) + " s; detected at " +
             std::to_string(f.detected_s) +
             " s and frozen: an obstacle for its neighbours (retried " + std::to_string(f.retries) +
             " times)";
      break;
    case Fault::Kind::kDisabled:
      what = "disabled from the start: frozen, an obstacle for its neighbours";
      break;
    case Fault::Kind::kSlow:
      what = "motors at " + std::to_string(fault.fraction) +
             " of the commanded speed; the planner re-planned every step from the measured "
             "angles";
      break;
    case Fault::Kind::kDropped:
    case Fault::Kind::kDelayed:
      what = std::to_string(f.commands_dropped + f.commands_late) +
             " commands lost (the drive held for those steps), " +
             std::to_string(f.commands_delayed) + " started late";
      break;
  }
  if (f.detected && fault.kind != Fault::Kind::kStuck && fault.kind != Fault::Kind::kDisabled)
    what += "; seen not to follow at " + std::to_string(f.detected_s) + " s and frozen, " +
            std::to_string(f.retries) + " retries";
  return what + "; " + outcome_name(f.outcome);
}

Json fault_json(const FaultReport& f) {
  const Fault& fault = f.fault;
  Json e = {{"kind", fault_kind_name(fault.kind)},
            {"id", fault.id},
            {"outcome", outcome_name(f.outcome)},
            {"final_error_mm", f.final_error_mm}};
  switch (fault.kind) {
    case Fault::Kind::kStuck:
      e["joint"] = fault.joint == 0 ? "alpha" : "beta";
      e["t_s"] = fault.t_s;
      break;
    case Fault::Kind::kDisabled:
      e["known_at_start"] = true;
      break;
    case Fault::Kind::kSlow:
      e["fraction"] = fault.fraction;
      break;
    case Fault::Kind::kDropped:
      e["probability"] = fault.probability;
      e["t_s"] = fault.t_s;
      break;
    case Fault::Kind::kDelayed:
      e["delay_s"] = fault.delay_s;
      e["t_s"] = fault.t_s;
      break;
  }
  for (const FaultField& field : kFaultFields)
    if (field.reported(f)) std::visit([&](auto m) { e[field.name] = f.*m; }, field.member);
  e["what_happened"] = what_happened(f);
  return e;
}

}  // namespace

std::string replay_report_json(const Scene& scene, const ReplayResult& r,
                               const TwinOptions& options) {
  Json j;
  j["verdict"] = r.verdict();
  j["positioners"] = scene.arms.size();
  j["model"] = scene.model.name;
  j["substep_s"] = options.substep_s;
  j["near_margin_mm"] = options.near_margin_mm;
  j["drives"] = options.dynamics ? "dynamics" : "ideal";
  j["surfaces"] = options.bodies ? "bodies" : "envelope";
  if (options.bodies) {
    // The true 3-D clearance where it is known: the least over the pairs within the margin.
    const ContactEpisode* least = closest_episode(r);
    j["bodies"] =
        least ? Json{{"min_distance_mm", least->deepest.distance_mm},
                     {"id_a", least->id_a},
                     {"id_b", least->id_b},
                     {"links", contact_surfaces(scene.model, *least)},
                     {"t_s", least->deepest.t_s}}
              : Json{{"min_distance_mm", nullptr}, {"note", "no pair came within the near margin"}};
    // Beside it, what the envelope says of the same poses.
    j["bodies"]["envelope_min_clearance_mm"] = std::isfinite(r.envelope_min_clearance_mm)
                                                   ? Json(r.envelope_min_clearance_mm)
                                                   : Json(nullptr);
  }
  j["substeps"] = r.substeps;
  j["simulated_s"] = r.simulated_s;
  j["max_tracking_error_deg"] = r.max_tracking_error_rad * kDegPerRad;
  j["follow_faults"] = Json::array();
  for (const FollowFault& f : r.follow_faults)
    j["follow_faults"].push_back({{"id", f.id},
                                  {"joint", f.joint},
                                  {"what", f.what},
                                  {"t_s", f.t_s},
                                  {"value", f.value},
                                  {"limit", f.limit}});
  add_episodes(j, scene, r.contacts, r.near_contacts);
  Json fin = Json::array();
  double worst = 0;
  for (size_t i = 0; i < scene.arms.size(); ++i) {
    const Vec2 fiber = fiber_position(scene.arms[i], r.final_pose[i]);
    Json p = {{"id", scene.layout.positioners[i].id},
              {"x_mm", fiber.x()},
              {"y_mm", fiber.y()},
              {"alpha_deg", r.final_pose[i].alpha * kDegPerRad},
              {"beta_deg", r.final_pose[i].beta * kDegPerRad}};
    if (scene.target_of[i] >= 0) {
      p["error_mm"] = r.final_error_mm[i];
      p["on_target"] = r.final_error_mm[i] <= scene.model.positioning_tolerance_mm;
      worst = std::max(worst, r.final_error_mm[i]);
    }
    fin.push_back(p);
  }
  j["final"] = fin;
  j["max_final_error_mm"] = worst;
  if (!r.max_lag_rad.empty()) {
    // The drives' response: who lagged most where the trajectory had them.
    const DriveDynamics& d = *options.dynamics;
    Json dyn = {{"alpha_max_acceleration_deg_s2", d.alpha.max_acceleration * kDegPerRad},
                {"beta_max_acceleration_deg_s2", d.beta.max_acceleration * kDegPerRad},
                {"alpha_time_constant_s", d.alpha.time_constant_s},
                {"beta_time_constant_s", d.beta.time_constant_s},
                {"alpha_step_deg", d.alpha.step * kDegPerRad},
                {"beta_step_deg", d.beta.step * kDegPerRad}};
    std::vector<size_t> order(r.max_lag_rad.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return r.max_lag_rad[a] > r.max_lag_rad[b]; });
    dyn["max_lag_deg"] = order.empty() ? 0.0 : r.max_lag_rad[order[0]] * kDegPerRad;
    dyn["most_lagging"] = Json::array();
    for (size_t k = 0; k < std::min<size_t>(10, order.size()); ++k)
      dyn["most_lagging"].push_back({{"id", scene.layout.positioners[order[k]].id},
                                     {"max_lag_deg", r.max_lag_rad[order[k]] * kDegPerRad}});
    j["dynamics"] = dyn;
  }
  if (!r.margins.empty()) {
    // Replayed as built: how the build changed the move's clearances and where fibers ended.
    const BuildSummary b = summarise_build(r, scene.model.positioning_tolerance_mm);
    Json a;
    a["min_clearance_mm"] = b.min_clearance_mm;
    a["planned_min_clearance_mm"] = b.planned_min_clearance_mm;
    a["max_loss_mm"] = b.max_loss_mm;
    a["tight_mm"] = kTightMm;
    a["max_fiber_offset_mm"] = b.max_fiber_offset_mm;
    a["fibers_beyond_tolerance"] = b.fibers_beyond_tolerance;
    a["tightest_pairs"] = Json::array();
    for (const PairMargin& m : tightest_pairs(r, 20))
      a["tightest_pairs"].push_back({{"id_a", m.id_a},
                                     {"id_b", m.id_b},
                                     {"min_clearance_mm", m.min_clearance_mm},
                                     {"planned_min_clearance_mm", m.planned_min_clearance_mm},
                                     {"max_loss_mm", m.max_loss_mm}});
    j["as_built"] = a;
  }
  return j.dump(1) + "\n";
}

std::string monte_carlo_report_json(const Scene& scene, const MonteCarloResult& mc,
                                    const TwinOptions& twin, const BuildSpread& s,
                                    const TrialOptions& o) {
  Json j;
  j["verdict"] = mc.trials_in_contact == 0 ? "clean" : "contact";
  j["positioners"] = scene.arms.size();
  j["model"] = scene.model.name;
  j["trials"] = o.trials;
  j["seed"] = o.seed;
  j["substep_s"] = twin.substep_s;
  j["near_margin_mm"] = twin.near_margin_mm;
  j["spread"] = {{"alpha_length_sd_mm", s.alpha_length_sd_mm},
                 {"beta_length_sd_mm", s.beta_length_sd_mm},
                 {"base_sd_mm", s.base_sd_mm},
                 {"alpha_offset_sd_deg", s.alpha_offset_sd * kDegPerRad},
                 {"beta_offset_sd_deg", s.beta_offset_sd * kDegPerRad},
                 {"alpha_backlash_max_deg", s.alpha_backlash_max * kDegPerRad},
                 {"beta_backlash_max_deg", s.beta_backlash_max * kDegPerRad}};
  j["trials_in_contact"] = mc.trials_in_contact;
  j["contact_probability"] =
      static_cast<double>(mc.trials_in_contact) / static_cast<double>(std::max(1L, o.trials));
  j["planned_min_clearance_mm"] = mc.planned_min_clearance_mm;
  j["tight_mm"] = kTightMm;
  j["recommended_clearance_mm"] = mc.recommended_clearance_mm;
  j["rows"] = Json::array();
  for (const TrialOutcome& t : mc.trials)
    j["rows"].push_back({{"trial", t.trial},
                         {"contacts", t.contacts},
                         {"min_clearance_mm", t.min_clearance_mm},
                         {"max_loss_mm", t.max_loss_mm},
                         {"max_fiber_offset_mm", t.max_fiber_offset_mm},
                         {"fibers_beyond_tolerance", t.fibers_off},
                         {"followed", t.followed}});
  j["pairs"] = Json::array();
  for (const PairRisk& p : mc.pairs)
    j["pairs"].push_back({{"id_a", p.id_a},
                          {"id_b", p.id_b},
                          {"trials_in_contact", p.trials_in_contact},
                          {"contact_probability", p.contact_probability},
                          {"min_clearance_mm", p.min_clearance_mm},
                          {"planned_min_clearance_mm", p.planned_min_clearance_mm},
                          {"max_loss_mm", p.max_loss_mm}});
  return j.dump(1) + "\n";
}

std::string closed_loop_report_json(const Problem& p, const ClosedLoopResult& r,
                                    const ClosedLoopOptions& o) {
  const Scene& s = *p.scene;
  Json j;
  j["verdict"] = r.contacts.empty() ? "clean" : "contact";
  j["positioners"] = p.size();
  j["targets"] = r.targets;
  j["converged"] = r.converged;
  j["steps"] = r.steps;
  j["makespan_s"] = r.makespan_s;
  j["lower_bound_s"] = p.lower_bound_s;
  j["stop_reason"] = r.stop_reason;
  j["resumed_at_step"] = r.resumed_at_step;
  j["guard"] = p.params.async_guard ? "asynchronous" : "synchronous";
  j["dt_s"] = p.params.dt_s;
  j["substeps_per_step"] = o.substeps_per_step;
  j["noise_deg"] = o.noise_deg;
  j["seed"] = o.seed;
  j["max_tracking_error_deg"] = r.max_tracking_error_rad / kRadPerDeg;
  add_episodes(j, s, r.contacts, r.near_contacts);
  j["faults"] = Json::array();
  for (const FaultReport& f : r.faults) j["faults"].push_back(fault_json(f));
  Json outcomes = Json::object();
  for (size_t i = 0; i < p.size(); ++i) {
    const std::string name = outcome_name(r.outcome[i]);
    if (!outcomes.contains(name)) outcomes[name] = Json::array();
    outcomes[name].push_back(s.layout.positioners[i].id);
  }
  j["outcomes"] = outcomes;
  return j.dump(1) + "\n";
}

}  // namespace fibertwin
