#include "render/state.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/input_file.h"
#include "models/json_integer.h"
#include "models/kinematics.h"

namespace fibertwin::render {

namespace {

// The first of `keys` present in `j` as a number.
const nlohmann::json* number_field(const nlohmann::json& j,
                                   std::initializer_list<const char*> keys) {
  for (const char* k : keys) {
    auto it = j.find(k);
    if (it != j.end() && it->is_number()) return &*it;
  }
  return nullptr;
}

}  // namespace

std::vector<Contact> read_contacts(const std::string& path) {
  const nlohmann::json j = nlohmann::json::parse(read_input_file(path), nullptr, false);
  if (j.is_discarded())
    throw InputError(path, 0, "not JSON: give the report written by `fibertwin twin`");
  const nlohmann::json* list = nullptr;
  if (j.is_array())
    list = &j;
  else if (j.is_object() && j.contains("contacts") && j["contacts"].is_array())
    list = &j["contacts"];
  std::vector<Contact> out;
  if (!list) return out;
  for (const auto& e : *list) {
    if (!e.is_object()) continue;
    const nlohmann::json* t = number_field(e, {"t_s", "t", "time_s"});
    const nlohmann::json* first = number_field(e, {"first_s", "begin_s", "t_start_s"});
    const nlohmann::json* last = number_field(e, {"last_s", "end_s", "t_end_s"});
    if (!first) first = t;
    if (!last) last = first;
    if (!first) continue;
    Contact c;
    c.first_s = first->get<double>();
    c.last_s = last->get<double>();
    if (!std::isfinite(c.first_s) || !std::isfinite(c.last_s)) continue;
    if (c.last_s < c.first_s) std::swap(c.first_s, c.last_s);
    if (t && t != first && std::isfinite(t->get<double>())) c.deepest_s = t->get<double>();
    for (const char* key : {"layer", "links"})  // envelope layer, or the 3-D bodies' links
      if (auto it = e.find(key); it != e.end() && it->is_string()) c.layer = it->get<std::string>();
    if (auto it = e.find("ids"); it != e.end() && it->is_array()) {
      for (const auto& id : *it)
        if (id.is_number_integer()) c.ids.push_back(json_integer<int>(id, "contacts: ids"));
    } else {
      for (const char* k : {"id_a", "id_b", "a", "b", "id"})
        if (auto f = e.find(k); f != e.end() && f->is_number_integer())
          c.ids.push_back(json_integer<int>(*f, std::string("contacts: ") + k));
    }
    if (!c.ids.empty()) out.push_back(std::move(c));
  }
  return out;
}

std::vector<double> frame_times(const Trajectory& tr, double fps) {
  if (tr.samples() == 0) return {};
  if (fps <= 0) return tr.times;
  std::vector<double> out;
  const double end = tr.times.back();
  for (long k = 0;; ++k) {
    const double t = static_cast<double>(k) / fps;
    if (t >= end - 1e-9) break;
    out.push_back(t);
  }
  out.push_back(end);
  return out;
}

Snapshot snapshot_at(const Scene& scene, const Trajectory& tr, double t_s,
                     const std::vector<Contact>& contacts, double contact_window_s) {
  const size_t n = tr.positioners;
  Snapshot s;
  s.poses.resize(n);
  s.status.assign(n, Status::kIdle);
  if (tr.samples() == 0) return s;
  t_s = std::clamp(t_s, tr.times.front(), tr.times.back());
  s.t_s = t_s;
  // The sample interval [k0, k1] holding t_s; at a sample time, the interval that ends there,
  // so that "moving" means "moved to get here".
  size_t k1 = static_cast<size_t>(std::lower_bound(tr.times.begin(), tr.times.end(), t_s) -
                                  tr.times.begin());
  k1 = std::min(k1, tr.samples() - 1);
  // At t = 0 the interval that starts there: whatever leaves its start pose is moving.
  if (k1 == 0 && tr.samples() > 1) k1 = 1;
  const size_t k0 = k1 > 0 ? k1 - 1 : 0;
  const double span = tr.times[k1] - tr.times[k0];
  const double u = span > 0 ? std::clamp((t_s - tr.times[k0]) / span, 0.0, 1.0) : 1.0;
  const bool final_sample = k1 + 1 == tr.samples() && u >= 1.0;

  std::unordered_map<int, size_t> index_of;
  for (size_t i = 0; i < n; ++i) index_of[scene.layout.positioners[i].id] = i;
  std::vector<char> in_contact(n, 0);
  for (const Contact& c : contacts)
    if (t_s >= c.first_s - contact_window_s && t_s <= c.last_s + contact_window_s)
      for (int id : c.ids)
        if (auto it = index_of.find(id); it != index_of.end()) in_contact[it->second] = 1;

  const double tolerance = scene.model.positioning_tolerance_mm;
  for (size_t i = 0; i < n; ++i) {
    const JointPose a = tr.pose(k0, i), b = tr.pose(k1, i);
    s.poses[i] = {a.alpha + u * (b.alpha - a.alpha), a.beta + u * (b.beta - a.beta)};
    // The move is over at the final sample: whatever has not arrived is deadlocked.
    const bool moving = !final_sample && (a.alpha != b.alpha || a.beta != b.beta);
    s.moving += moving;
    const int t = scene.target_of[i];
    Status st = moving ? Status::kMoving : Status::kIdle;
    if (t >= 0) {
      ++s.targets;
      const Vec2 fiber = fiber_position(scene.arms[i], s.poses[i]);
      const bool converged =
          (fiber - scene.targets.targets[static_cast<size_t>(t)].position).norm() <= tolerance;
      s.converged += converged;
      if (converged)
        st = Status::kConverged;
      else if (!moving)
        st = final_sample ? Status::kDeadlocked : Status::kStalled;
    }
    if (in_contact[i]) st = Status::kContact;
    s.status[i] = st;
  }
  return s;
}

}  // namespace fibertwin::render
