#include "scenes/point_paths.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/input_file.h"
#include "scenes/atomic_file.h"
#include "scenes/internal/json_lines.h"
#include "scenes/scene.h"

namespace fibertwin {

namespace {

constexpr const char* kJointName[2] = {"alpha", "beta"};
constexpr const char* kFormat = "fibertwin-points/1";
// What the file's six decimals of degrees and seconds may cost a speed or a range.
constexpr double kAngleSlack = 2e-6 * kRadPerDeg;
constexpr double kTimeSlack = 2e-6;

// The angle of joint list `p` at time `t` (linear between points, held after the last).
double angle_at(const std::vector<PointPaths::Point>& p, size_t& at, double t) {
  while (at + 1 < p.size() && p[at + 1].t_s <= t) ++at;
  if (at + 1 >= p.size()) return p.back().angle;
  const PointPaths::Point &a = p[at], &b = p[at + 1];
  // Lists out of order are violations (point_path_violations); even so, never a division by 0.
  if (!(t > a.t_s) || !(b.t_s > a.t_s)) return a.angle;
  const double u = (t - a.t_s) / (b.t_s - a.t_s);
  return a.angle + u * (b.angle - a.angle);
}

}  // namespace

std::vector<size_t> simplified_samples(const std::vector<double>& t, const std::vector<double>& q,
                                       double max_error) {
  FIBERTWIN_DEMAND(t.size() == q.size() && !t.empty(), "simplified_samples: empty or unequal");
  std::vector<uint8_t> keep(t.size(), 0);
  keep.front() = keep.back() = 1;
  // Ramer-Douglas-Peucker with an explicit stack: a span keeps its worst sample when the chord
  // misses it by more than the error, and both halves are looked at again.
  std::vector<std::pair<size_t, size_t>> spans;
  if (t.size() > 2) spans.push_back({0, t.size() - 1});
  while (!spans.empty()) {
    const auto [a, b] = spans.back();
    spans.pop_back();
    double worst = -1;
    size_t at = a;
    for (size_t k = a + 1; k < b; ++k) {
      const double u = (t[k] - t[a]) / (t[b] - t[a]);
      const double miss = std::abs(q[a] + u * (q[b] - q[a]) - q[k]);
      if (miss > worst) worst = miss, at = k;
    }
    if (worst <= max_error) continue;
    keep[at] = 1;
    if (at - a > 1) spans.push_back({a, at});
    if (b - at > 1) spans.push_back({at, b});
  }
  std::vector<size_t> out;
  for (size_t k = 0; k < keep.size(); ++k)
    if (keep[k]) out.push_back(k);
  return out;
}

PointPaths point_paths(const Scene& scene, const Trajectory& tr,
                       const std::vector<double>& max_error) {
  FIBERTWIN_DEMAND(scene.model.drive && scene.model.drive->kind == DriveRules::Kind::kPoints,
                   "point_paths: the model has no point-list rule set");
  FIBERTWIN_DEMAND(tr.samples() > 0 && tr.positioners == scene.layout.positioners.size() &&
                       max_error.size() == tr.positioners,
                   "point_paths: a trajectory or errors of another scene");
  PointPaths out;
  out.rules = scene.model.drive->name;
  out.model = scene.model.name;
  out.max_error = scene.model.drive->max_error;
  std::vector<double> q(tr.samples());
  for (size_t i = 0; i < tr.positioners; ++i) {
    if (scene.layout.positioners[i].obstacle_radius) continue;  // a fixed obstacle: no motor
    PointPaths::Unit& u = out.units.emplace_back();
    u.id = scene.layout.positioners[i].id;
    for (int joint = 0; joint < 2; ++joint) {
      for (size_t k = 0; k < tr.samples(); ++k)
        q[k] = joint == 0 ? tr.pose(k, i).alpha : tr.pose(k, i).beta;
      for (size_t k : simplified_samples(tr.times, q, max_error[i]))
        u.joint[joint].push_back({q[k], tr.times[k]});
    }
  }
  return out;
}

Trajectory point_paths_trajectory(const PointPaths& paths, const Scene& scene,
                                  const std::string& origin) {
  const Layout& layout = scene.layout;
  std::map<int, const PointPaths::Unit*> by_id;
  for (const PointPaths::Unit& u : paths.units) by_id[u.id] = &u;
  std::vector<const PointPaths::Unit*> units;  // null: a fixed obstacle, held where it stands
  std::set<double> times = {0.0};
  for (const LayoutEntry& p : layout.positioners) {
    if (p.obstacle_radius) {
      units.push_back(nullptr);
      continue;
    }
    const auto it = by_id.find(p.id);
    if (it == by_id.end())
      throw InputError(
          origin, 0,
          "positioner " + std::to_string(p.id) + " of " + layout.origin + " has no point lists");
    units.push_back(it->second);
    for (int joint = 0; joint < 2; ++joint) {
      if (it->second->joint[joint].empty())
        throw InputError(
            origin, 0,
            "positioner " + std::to_string(p.id) + ": no " + kJointName[joint] + " points");
      for (const PointPaths::Point& x : it->second->joint[joint]) times.insert(x.t_s);
    }
  }
  Trajectory tr;
  tr.positioners = units.size();
  tr.times.assign(times.begin(), times.end());
  tr.alpha.assign(tr.times.size() * tr.positioners, 0);
  tr.beta.assign(tr.times.size() * tr.positioners, 0);
  for (size_t i = 0; i < units.size(); ++i) {
    size_t at[2] = {0, 0};
    for (size_t k = 0; k < tr.times.size(); ++k) {
      if (!units[i]) {
        tr.alpha[k * tr.positioners + i] = scene.start[i].alpha;
        tr.beta[k * tr.positioners + i] = scene.start[i].beta;
        continue;
      }
      tr.alpha[k * tr.positioners + i] = angle_at(units[i]->joint[0], at[0], tr.times[k]);
      tr.beta[k * tr.positioners + i] = angle_at(units[i]->joint[1], at[1], tr.times[k]);
    }
  }
  return tr;
}

std::vector<WaveformViolation> point_path_violations(const Scene& scene, const PointPaths& paths) {
  FIBERTWIN_DEMAND(scene.model.drive && scene.model.drive->kind == DriveRules::Kind::kPoints,
                   "point_path_violations: the model has no point-list rule set");
  std::vector<WaveformViolation> v;
  const auto add = [&](int id, int joint, size_t point, double t, std::string rule, double value,
                       double limit) {
    v.push_back({id, joint, static_cast<long>(point), t, std::move(rule), value, limit, "point"});
  };
  if (paths.rules != scene.model.drive->name || paths.model != scene.model.name) {
    add(0, 0, 0, 0,
        "rule set '" + paths.rules + "' of model '" + paths.model + "' is not the model's '" +
            scene.model.drive->name + "' of '" + scene.model.name + "'",
        0, 0);
    return v;
  }
  std::map<int, size_t> index;
  for (size_t i = 0; i < scene.layout.positioners.size(); ++i)
    index[scene.layout.positioners[i].id] = i;
  std::set<int> seen;
  for (const PointPaths::Unit& u : paths.units) {
    const auto it = index.find(u.id);
    if (it == index.end()) {
      add(u.id, 0, 0, 0, "not a positioner of " + scene.layout.origin, 0, 0);
      continue;
    }
    seen.insert(u.id);
    const Arm& arm = scene.arms[it->second];
    for (int joint = 0; joint < 2; ++joint) {
      const JointLimits& limits = joint == 0 ? arm.alpha : arm.beta;
      const std::vector<PointPaths::Point>& p = u.joint[joint];
      if (p.empty()) add(u.id, joint, 0, 0, "no points", 0, 1);
      for (size_t k = 0; k < p.size(); ++k) {
        const double deg = p[k].angle / kRadPerDeg;
        if (k == 0 && std::abs(p[k].t_s) > kTimeSlack)
          add(u.id, joint, k, p[k].t_s, "start time", p[k].t_s, 0);
        if (p[k].angle < limits.min - kAngleSlack)
          add(u.id, joint, k, p[k].t_s, "range", deg, limits.min / kRadPerDeg);
        if (p[k].angle > limits.max + kAngleSlack)
          add(u.id, joint, k, p[k].t_s, "range", deg, limits.max / kRadPerDeg);
        if (k == 0) continue;
        const double dt = p[k].t_s - p[k - 1].t_s;
        if (!(dt > 0)) {
          add(u.id, joint, k, p[k].t_s, "time order", p[k].t_s, p[k - 1].t_s);
          continue;
        }
        const double move = std::abs(p[k].angle - p[k - 1].angle);
        if (move > limits.max_speed * (dt + kTimeSlack) + kAngleSlack)
          add(u.id, joint, k, p[k].t_s, "max speed", move / dt / kRadPerDeg,
              limits.max_speed / kRadPerDeg);
      }
    }
  }
  for (const LayoutEntry& p : scene.layout.positioners)
    if (!p.obstacle_radius && !seen.count(p.id)) add(p.id, 0, 0, 0, "missing from the file", 0, 0);
  return v;
}

void write_point_paths(const std::string& path, const PointPaths& paths) {
  std::vector<const PointPaths::Unit*> order;
  for (const PointPaths::Unit& u : paths.units) order.push_back(&u);
  std::sort(order.begin(), order.end(),
            [](const PointPaths::Unit* a, const PointPaths::Unit* b) { return a->id < b->id; });
  write_file_atomically(path, [&](std::ostream& out) {
    const nlohmann::json head = {{"format", kFormat},
                                 {"rules", paths.rules},
                                 {"model", paths.model},
                                 {"max_error_deg", paths.max_error / kRadPerDeg}};
    std::string text = head.dump();
    text.pop_back();  // the closing brace: the positioners follow, one per line
    out << text << ",\n\"positioners\": [\n";
    for (size_t k = 0; k < order.size(); ++k) {
      out << "{\"id\": " << order[k]->id;
      for (int joint = 0; joint < 2; ++joint) {
        out << ", \"" << kJointName[joint] << "\": [";
        const std::vector<PointPaths::Point>& p = order[k]->joint[joint];
        for (size_t j = 0; j < p.size(); ++j) {
          char buf[64];
          std::snprintf(buf, sizeof buf, "%s[%.6f, %.6f]", j ? ", " : "", p[j].angle / kRadPerDeg,
                        p[j].t_s);
          out << buf;
        }
        out << "]";
      }
      out << (k + 1 < order.size() ? "},\n" : "}\n");
    }
    out << "]}\n";
  });
}

bool is_point_paths_file(const std::string& path) {
  return json_file_has_format(path, kFormat);
}

PointPaths read_point_paths(const std::string& path) {
  const std::string text = read_input_file(path);
  const nlohmann::json root = parse_json_text(text, path);
  const auto fail = [&](long line, const std::string& field, const std::string& what) {
    throw InputError(path, line, "field '" + field + "': " + what);
  };
  if (!root.is_object()) fail(1, "", "point paths are a JSON object");
  const auto text_field = [&](const char* key) {
    if (!root.contains(key) || !root[key].is_string()) fail(0, key, "missing or not a string");
    return root[key].get<std::string>();
  };
  if (text_field("format") != kFormat)
    fail(0, "format", std::string("expected \"") + kFormat + "\"");
  PointPaths paths;
  paths.rules = text_field("rules");
  paths.model = text_field("model");
  if (!root.contains("max_error_deg") || !root["max_error_deg"].is_number() ||
      !std::isfinite(root["max_error_deg"].get<double>()))
    fail(0, "max_error_deg", "missing or not a finite number");
  paths.max_error = root["max_error_deg"].get<double>() * kRadPerDeg;
  if (!root.contains("positioners") || !root["positioners"].is_array())
    fail(0, "positioners", "missing or not an array");
  std::set<int> seen;
  for (size_t k = 0; k < root["positioners"].size(); ++k) {
    const nlohmann::json& p = root["positioners"][k];
    const long line = array_object_line(text, k);
    const std::string field = "positioners[" + std::to_string(k) + "].";
    if (!p.is_object()) fail(line, field, "expected an object");
    PointPaths::Unit u;
    if (!p.contains("id") || !p["id"].is_number_integer() ||
        p["id"].get<long long>() < -1000000000 || p["id"].get<long long>() > 1000000000)
      fail(line, field + "id", "missing or not a whole number");
    u.id = static_cast<int>(p["id"].get<long long>());
    if (!seen.insert(u.id).second) fail(line, field + "id", "duplicate id " + std::to_string(u.id));
    for (int joint = 0; joint < 2; ++joint) {
      const char* key = kJointName[joint];
      if (!p.contains(key) || !p[key].is_array() || p[key].empty() || p[key].size() > 1000000)
        fail(line, field + key, "missing, empty or not an array");
      for (size_t j = 0; j < p[key].size(); ++j) {
        const nlohmann::json& x = p[key][j];
        const std::string at = field + key + "[" + std::to_string(j) + "]";
        if (!x.is_array() || x.size() != 2 || !x[0].is_number() || !x[1].is_number())
          fail(line, at, "a point is [degrees, seconds]");
        const double deg = x[0].get<double>(), t = x[1].get<double>();
        if (!std::isfinite(deg) || !std::isfinite(t) || std::abs(deg) > 1e4 || t < 0 || t > 1e6)
          fail(line, at, "degrees within +-1e4 and seconds in [0, 1e6]");
        u.joint[joint].push_back({deg * kRadPerDeg, t});
      }
    }
    paths.units.push_back(std::move(u));
  }
  return paths;
}

}  // namespace fibertwin
