// Replaying a trajectory file in the twin, and the `fibertwin validate` report.
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <tuple>

#include <nlohmann/json.hpp>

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
  std::vector<ContactEvent> events;
  auto collect = [&] { events.insert(events.end(), twin.events().begin(), twin.events().end()); };
  for (size_t k = 0; k + 1 < tr.samples(); ++k) {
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
        const double err = std::max(std::abs(q.alpha - ca), std::abs(q.beta - cb));
        FIBERTWIN_DEMAND(std::isfinite(err), "twin: a joint angle became non-finite");
        r.max_tracking_error_rad = std::max(r.max_tracking_error_rad, err);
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
    const int t = scene.target_of[i];
    if (t >= 0)
      r.final_error_mm[i] =
          (fiber_position(scene.arms[i], r.final_pose[i]) - scene.targets.targets[t].position)
              .norm();
  }
  return r;
}

namespace {

nlohmann::json episode_json(const Scene& scene, const ContactEpisode& ep, bool contact) {
  nlohmann::json j = {{"id_a", ep.id_a},
                      {"id_b", ep.id_b},
                      {"layer", scene.model.layers[ep.layer].name},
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

}  // namespace

std::string replay_report_json(const Scene& scene, const ReplayResult& r,
                               const TwinOptions& options) {
  nlohmann::json j;
  j["verdict"] = r.clean() ? "clean" : "contact";
  j["positioners"] = scene.arms.size();
  j["model"] = scene.model.name;
  j["substep_s"] = options.substep_s;
  j["near_margin_mm"] = options.near_margin_mm;
  j["substeps"] = r.substeps;
  j["simulated_s"] = r.simulated_s;
  j["max_tracking_error_deg"] = r.max_tracking_error_rad * kDegPerRad;
  j["contacts"] = nlohmann::json::array();
  for (const auto& ep : r.contacts) j["contacts"].push_back(episode_json(scene, ep, true));
  j["near_contacts"] = nlohmann::json::array();
  for (const auto& ep : r.near_contacts)
    j["near_contacts"].push_back(episode_json(scene, ep, false));
  nlohmann::json fin = nlohmann::json::array();
  double worst = 0;
  for (size_t i = 0; i < scene.arms.size(); ++i) {
    const Vec2 fiber = fiber_position(scene.arms[i], r.final_pose[i]);
    nlohmann::json p = {{"id", scene.layout.positioners[i].id},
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
  return j.dump(1) + "\n";
}

}  // namespace fibertwin
