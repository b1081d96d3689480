#include "scenes/waveform.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include <nlohmann/json.hpp>

#include "models/drive.h"
#include "models/error.h"
#include "models/input_file.h"
#include "scenes/atomic_file.h"
#include "scenes/internal/json_lines.h"

namespace fibertwin {

namespace {

constexpr const char* kJointName[2] = {"alpha", "beta"};
constexpr const char* kFormat = "fibertwin-waveform/1";
// A pose off its step grid by more than this share of a step is not a motor position (the
// trajectory file's 1e-6 degree grid is 1e-4 of a MOONS step).
constexpr double kGridSlack = 0.01;

double rad_per_step(const Waveform& w, int joint) {
  return 2 * std::numbers::pi / w.steps_per_rev[joint];
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

std::string WaveformViolation::message() const {
  std::string who =
      id == 0 ? "waveform" : "positioner " + std::to_string(id) + " " + kJointName[joint];
  return who + " " + where + " " + std::to_string(segment) + " (t " + number(t_s) + " s): " + rule +
         " (" + number(value) + ", limit " + number(limit) + ")";
}

WaveformConversion waveform_from_trajectory(const Scene& scene, const Trajectory& tr) {
  FIBERTWIN_DEMAND(scene.model.drive && scene.model.drive->kind == DriveRules::Kind::kSegments,
                   "waveform_from_trajectory: no segment rules");
  const DriveRules& rules = *scene.model.drive;
  WaveformConversion out;
  Waveform& w = out.waveform;
  w.rules = rules.name;
  w.model = scene.model.name;
  w.segment_s = rules.segment_s;
  w.steps_per_rev[0] = rules.alpha_steps_per_rev;
  w.steps_per_rev[1] = rules.beta_steps_per_rev;
  const size_t n = scene.layout.positioners.size();
  // Sample k must lie at the end of segment k: the driver has no other times.
  for (size_t k = 0; k < tr.samples(); ++k)
    if (std::abs(tr.times[k] - static_cast<double>(k) * w.segment_s) > 1e-6) {
      out.violations.push_back({0, 0, static_cast<long>(k), tr.times[k], "segment grid",
                                tr.times[k], static_cast<double>(k) * w.segment_s});
      return out;
    }
  const size_t segments = tr.samples() > 0 ? tr.samples() - 1 : 0;
  w.units.resize(n);
  for (size_t i = 0; i < n; ++i) {
    Waveform::Unit& u = w.units[i];
    u.id = scene.layout.positioners[i].id;
    u.start = tr.samples() > 0 ? tr.pose(0, i) : scene.start[i];
    for (int joint = 0; joint < 2; ++joint) {
      const double step = rad_per_step(w, joint);
      const double q0 = joint == 0 ? u.start.alpha : u.start.beta;
      long last = 0;
      u.steps[joint].assign(segments, 0);
      for (size_t k = 1; k < tr.samples(); ++k) {
        const JointPose p = tr.pose(k, i);
        const double exact = ((joint == 0 ? p.alpha : p.beta) - q0) / step;
        const long at = std::lround(exact);
        if (std::abs(exact - static_cast<double>(at)) > kGridSlack)
          out.violations.push_back({u.id, joint, static_cast<long>(k - 1), tr.times[k - 1],
                                    "step grid", exact, static_cast<double>(at)});
        u.steps[joint][k - 1] = static_cast<int>(at - last);
        last = at;
      }
    }
  }
  return out;
}

std::vector<WaveformViolation> waveform_violations(const Model& model, const Waveform& w) {
  FIBERTWIN_DEMAND(model.drive && model.drive->kind == DriveRules::Kind::kSegments,
                   "waveform_violations: no segment rules");
  const DriveRules& rules = *model.drive;
  std::vector<WaveformViolation> v;
  if (w.rules != rules.name || std::abs(w.segment_s - rules.segment_s) > 1e-9 ||
      w.steps_per_rev[0] != rules.alpha_steps_per_rev ||
      w.steps_per_rev[1] != rules.beta_steps_per_rev) {
    v.push_back({0, 0, 0, 0, "rule set '" + w.rules + "' is not the model's '" + rules.name + "'",
                 w.segment_s, rules.segment_s});
    return v;
  }
  const long segments = static_cast<long>(w.segments());
  if (segments > rules.max_segments)
    v.push_back({0, 0, rules.max_segments, rules.max_segments * w.segment_s, "too many segments",
                 static_cast<double>(segments), static_cast<double>(rules.max_segments)});
  const JointDrive drive[2] = {joint_drive(model, 0), joint_drive(model, 1)};
  for (const Waveform::Unit& u : w.units)
    for (int joint = 0; joint < 2; ++joint) {
      const JointDrive& d = drive[joint];
      const std::vector<int>& s = u.steps[joint];
      // Rest before the first segment and after the last: starting and stopping are changes too.
      for (long k = 0; k <= segments; ++k) {
        const long cur = k < segments ? s[static_cast<size_t>(k)] : 0;
        const long prev = k > 0 ? s[static_cast<size_t>(k - 1)] : 0;
        const double t = static_cast<double>(k) * w.segment_s;
        const auto add = [&](const char* rule, long value, long limit) {
          v.push_back(
              {u.id, joint, k, t, rule, static_cast<double>(value), static_cast<double>(limit)});
        };
        const long size = std::abs(cur);
        if (size != 0 && size < d.lo)
          add(size < rules.min_steps ? "min steps" : "min speed", size, d.lo);
        if (size > d.hi) add(size > rules.max_steps ? "max steps" : "max speed", size, d.hi);
        const long change = std::abs(cur - prev);
        if ((prev < 0 && cur > 0) || (prev > 0 && cur < 0))
          add("reversal without a stop", cur, 0);
        else if (change > d.change)
          add(change > rules.max_step_change ? "step change" : "relative speed change", change,
              d.change);
      }
    }
  return v;
}

Trajectory waveform_trajectory(const Waveform& w, const Layout& layout, const std::string& origin) {
  std::map<int, const Waveform::Unit*> by_id;
  for (const Waveform::Unit& u : w.units) by_id[u.id] = &u;
  Trajectory tr;
  tr.positioners = layout.positioners.size();
  const size_t segments = w.segments();
  for (size_t k = 0; k <= segments; ++k) tr.times.push_back(static_cast<double>(k) * w.segment_s);
  tr.alpha.assign(tr.times.size() * tr.positioners, 0);
  tr.beta.assign(tr.times.size() * tr.positioners, 0);
  for (size_t i = 0; i < tr.positioners; ++i) {
    const auto it = by_id.find(layout.positioners[i].id);
    if (it == by_id.end())
      throw InputError(origin, 0,
                       "positioner " + std::to_string(layout.positioners[i].id) + " of " +
                           layout.origin + " has no waveform");
    const Waveform::Unit& u = *it->second;
    long at[2] = {0, 0};
    for (size_t k = 0; k <= segments; ++k) {
      if (k > 0)
        for (int joint = 0; joint < 2; ++joint) at[joint] += u.steps[joint][k - 1];
      tr.alpha[k * tr.positioners + i] =
          quantize_angle(u.start.alpha + static_cast<double>(at[0]) * rad_per_step(w, 0));
      tr.beta[k * tr.positioners + i] =
          quantize_angle(u.start.beta + static_cast<double>(at[1]) * rad_per_step(w, 1));
    }
  }
  if (by_id.size() != layout.positioners.size())
    throw InputError(origin, 0,
                     "the waveform has " + std::to_string(by_id.size()) + " positioners, " +
                         layout.origin + " " + std::to_string(layout.positioners.size()));
  return tr;
}

void write_waveform(const std::string& path, const Waveform& w, WaveformFormat format) {
  std::vector<const Waveform::Unit*> order;
  for (const Waveform::Unit& u : w.units) order.push_back(&u);
  std::sort(order.begin(), order.end(),
            [](const Waveform::Unit* a, const Waveform::Unit* b) { return a->id < b->id; });
  write_file_atomically(path, [&](std::ostream& out) {
    if (format == WaveformFormat::kStepsTable) {
      out << "id,motor,t_s,steps\n";
      for (const Waveform::Unit* u : order)
        for (int joint = 0; joint < 2; ++joint)
          for (size_t k = 0; k < u->steps[joint].size(); ++k)
            if (u->steps[joint][k] != 0) {
              char buf[96];
              std::snprintf(buf, sizeof buf, "%d,%s,%.6f,%d\n", u->id, kJointName[joint],
                            static_cast<double>(k) * w.segment_s, u->steps[joint][k]);
              out << buf;
            }
      return;
    }
    nlohmann::json head = {{"format", kFormat},
                           {"rules", w.rules},
                           {"model", w.model},
                           {"segment_s", w.segment_s},
                           {"alpha_steps_per_rev", w.steps_per_rev[0]},
                           {"beta_steps_per_rev", w.steps_per_rev[1]},
                           {"segments", w.segments()}};
    std::string text = head.dump();
    text.pop_back();  // the closing brace: the positioners follow, one per line
    out << text << ",\n\"positioners\": [\n";
    for (size_t k = 0; k < order.size(); ++k) {
      const Waveform::Unit& u = *order[k];
      char buf[128];
      std::snprintf(buf, sizeof buf,
                    "{\"id\": %d, \"alpha_start_deg\": %.6f, \"beta_start_deg\": %.6f", u.id,
                    u.start.alpha / kRadPerDeg, u.start.beta / kRadPerDeg);
      out << buf;
      for (int joint = 0; joint < 2; ++joint)
        out << ", \"" << kJointName[joint] << "\": " << nlohmann::json(u.steps[joint]).dump();
      out << (k + 1 < order.size() ? "},\n" : "}\n");
    }
    out << "]}\n";
  });
}

Waveform read_waveform(const std::string& path) {
  const std::string text = read_input_file(path);
  const nlohmann::json root = parse_json_text(text, path);
  const auto fail = [&](long line, const std::string& field, const std::string& what) {
    throw InputError(path, line, "field '" + field + "': " + what);
  };
  if (!root.is_object()) fail(1, "", "a waveform is a JSON object");
  const auto text_field = [&](const char* key) {
    if (!root.contains(key) || !root[key].is_string()) fail(0, key, "missing or not a string");
    return root[key].get<std::string>();
  };
  const auto number_field = [&](const nlohmann::json& o, const std::string& field, const char* key,
                                long line) {
    if (!o.contains(key) || !o[key].is_number()) fail(line, field + key, "missing or not a number");
    const double v = o[key].get<double>();
    if (!std::isfinite(v)) fail(line, field + key, "not finite");
    return v;
  };
  if (text_field("format") != kFormat)
    fail(0, "format", std::string("expected \"") + kFormat + "\"");
  Waveform w;
  w.rules = text_field("rules");
  w.model = text_field("model");
  w.segment_s = number_field(root, "", "segment_s", 0);
  w.steps_per_rev[0] = number_field(root, "", "alpha_steps_per_rev", 0);
  w.steps_per_rev[1] = number_field(root, "", "beta_steps_per_rev", 0);
  const double segments = number_field(root, "", "segments", 0);
  if (!(w.segment_s > 0) || !(w.steps_per_rev[0] >= 1) || !(w.steps_per_rev[1] >= 1))
    fail(0, "segment_s", "segment_s and the steps per turn must be positive");
  if (segments < 0 || segments > 1e6 || segments != std::floor(segments))
    fail(0, "segments", "must be a whole number in [0, 1e6]");
  if (!root.contains("positioners") || !root["positioners"].is_array())
    fail(0, "positioners", "missing or not an array");
  std::map<int, long> seen;
  for (size_t k = 0; k < root["positioners"].size(); ++k) {
    const nlohmann::json& p = root["positioners"][k];
    const long line = array_object_line(text, k);
    const std::string field = "positioners[" + std::to_string(k) + "].";
    if (!p.is_object()) fail(line, field, "expected an object");
    Waveform::Unit u;
    const double id = number_field(p, field, "id", line);
    if (id != std::floor(id) || std::abs(id) > 1e9) fail(line, field + "id", "not a whole number");
    u.id = static_cast<int>(id);
    if (!seen.emplace(u.id, line).second)
      fail(line, field + "id", "duplicate id " + std::to_string(u.id));
    u.start.alpha = number_field(p, field, "alpha_start_deg", line) * kRadPerDeg;
    u.start.beta = number_field(p, field, "beta_start_deg", line) * kRadPerDeg;
    for (int joint = 0; joint < 2; ++joint) {
      const char* key = kJointName[joint];
      if (!p.contains(key) || !p[key].is_array())
        fail(line, field + key, "missing or not an array");
      if (p[key].size() != static_cast<size_t>(segments))
        fail(line, field + key,
             std::to_string(p[key].size()) + " segments, the waveform has " +
                 std::to_string(static_cast<long>(segments)));
      for (size_t s = 0; s < p[key].size(); ++s) {
        const nlohmann::json& x = p[key][s];
        // Compared as they are: std::abs of the most negative integer overflows.
        const long long steps = x.is_number_integer() ? x.get<long long>() : 0;
        if (!x.is_number_integer() || steps < -1000000 || steps > 1000000 ||
            (x.is_number_unsigned() && x.get<unsigned long long>() > 1000000))
          fail(line, field + key + "[" + std::to_string(s) + "]",
               "a segment's steps are a whole number within +-1e6");
        u.steps[joint].push_back(static_cast<int>(steps));
      }
    }
    w.units.push_back(std::move(u));
  }
  return w;
}

}  // namespace fibertwin
