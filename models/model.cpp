#include "models/model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <set>
#include <sstream>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/input_file.h"
#include "models/internal/builtin_models.h"
#include "models/units.h"

namespace fibertwin {

namespace {

using nlohmann::json;

// Parses one model object strictly: every key must be known, every number finite, and every
// cited source must be declared in "sources".
class StrictReader {
 public:
  StrictReader(const json& root, std::string origin) : root_(root), origin_(std::move(origin)) {
    if (!root_.is_object()) fail("", "expected a JSON object");
    if (root_.contains("sources")) {
      if (!root_["sources"].is_object()) fail("sources", "must be an object of name: text");
      for (const auto& [key, value] : root_["sources"].items()) sources_.insert(key);
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw InputError(origin_, 0, (key.empty() ? "" : "key '" + key + "': ") + message);
  }

  // Rejects keys of `object` (at `path`) that are not in `allowed`.
  void only_keys(const json& object, const std::string& path,
                 std::initializer_list<const char*> allowed) const {
    for (const auto& item : object.items()) {
      // A plain local, not a structured binding: clang 14 (the fuzz build) cannot capture those.
      const std::string& key = item.key();
      bool known = std::any_of(allowed.begin(), allowed.end(),
                               [&](const char* name) { return key == name; });
      if (!known) {
        std::string hint;
        for (const char* name : allowed) hint += std::string(hint.empty() ? "" : ", ") + name;
        fail(join(path, key), "unknown key (expected one of: " + hint + ")");
      }
    }
  }

  // A number given as a plain number or as {"value": x, "source": "name ..."}.
  double number(const json& object, const std::string& path, const char* key) const {
    const std::string where = join(path, key);
    if (!object.contains(key)) fail(where, "missing");
    const json& item = object[key];
    const json* value = &item;
    if (item.is_object()) {
      only_keys(item, where, {"value", "source"});
      if (!item.contains("value")) fail(where, "missing 'value'");
      if (!item.contains("source") || !item["source"].is_string())
        fail(where, "missing 'source' (every number cites where it comes from)");
      cited(item["source"].get<std::string>(), where);
      value = &item["value"];
    }
    if (!value->is_number()) fail(where, "expected a number");
    const double v = value->get<double>();
    if (!std::isfinite(v)) fail(where, "expected a finite number");
    return v;
  }

  // A source's first word must name a declared source.
  void cited(const std::string& source, const std::string& where) const {
    const std::string first = source.substr(0, source.find_first_of(" ("));
    if (sources_.count(first) == 0)
      fail(where, "source '" + first + "' is not declared in \"sources\"");
  }

  // An optional number (0 when absent) that must lie in [lo, hi]; `range` says so when not.
  double optional_in(const json& object, const std::string& path, const char* key, double lo,
                     double hi, const char* range) const {
    if (!object.contains(key)) return 0;
    const double v = number(object, path, key);
    if (!(v >= lo && v <= hi)) fail(join(path, key), range);
    return v;
  }

  std::string text(const json& object, const std::string& path, const char* key) const {
    if (!object.contains(key) || !object[key].is_string())
      fail(join(path, key), "missing or not a string");
    return object[key].get<std::string>();
  }

  const json& root() const { return root_; }

 private:
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  const json& root_;
  std::string origin_;
  std::set<std::string> sources_;
};

JointLimits read_joint(const StrictReader& r, const char* name) {
  if (!r.root().contains(name) || !r.root()[name].is_object())
    r.fail(name, "missing or not an object");
  const json& j = r.root()[name];
  r.only_keys(j, name, {"min_deg", "max_deg", "datum_deg", "max_speed_deg_s", "min_speed_deg_s"});
  JointLimits limits;
  limits.min = r.number(j, name, "min_deg") * kRadPerDeg;
  limits.max = r.number(j, name, "max_deg") * kRadPerDeg;
  limits.datum = r.number(j, name, "datum_deg") * kRadPerDeg;
  limits.max_speed = r.number(j, name, "max_speed_deg_s") * kRadPerDeg;
  limits.min_speed =
      j.contains("min_speed_deg_s") ? r.number(j, name, "min_speed_deg_s") * kRadPerDeg : 0;
  const std::string n = name;
  if (!(limits.min < limits.max)) r.fail(n + ".min_deg", "must be below max_deg");
  if (limits.max - limits.min > 4 * std::numbers::pi)
    r.fail(n + ".max_deg", "the joint range exceeds 720 degrees; is it in radians or wrong?");
  if (limits.datum < limits.min || limits.datum > limits.max)
    r.fail(n + ".datum_deg", "the datum lies outside [min_deg, max_deg]");
  if (!(limits.max_speed > 0)) r.fail(n + ".max_speed_deg_s", "must be positive");
  if (limits.min_speed < 0 || limits.min_speed > limits.max_speed)
    r.fail(n + ".min_speed_deg_s", "must lie in [0, max_speed_deg_s]");
  return limits;
}

// The spread of built units: standard deviations and the largest backlash, in [0, bound].
BuildSpread read_as_built(const StrictReader& r) {
  const json& a = r.root()["as_built"];
  if (!a.is_object()) r.fail("as_built", "expected an object");
  r.only_keys(a, "as_built",
              {"alpha_length_sd_mm", "beta_length_sd_mm", "base_sd_mm", "alpha_offset_sd_deg",
               "beta_offset_sd_deg", "alpha_backlash_max_deg", "beta_backlash_max_deg"});
  // Bounds that catch a wrong unit (radians for degrees, micrometres for millimetres): a unit
  // built a millimetre or two degrees off nominal is not a unit the planner's model describes.
  auto value = [&](const char* key, bool angle) {
    return angle
               ? r.optional_in(a, "as_built", key, 0, 2, "must lie in [0, 2] degrees") * kRadPerDeg
               : r.optional_in(a, "as_built", key, 0, 1, "must lie in [0, 1] mm");
  };
  BuildSpread s;
  s.alpha_length_sd_mm = value("alpha_length_sd_mm", false);
  s.beta_length_sd_mm = value("beta_length_sd_mm", false);
  s.base_sd_mm = value("base_sd_mm", false);
  s.alpha_offset_sd = value("alpha_offset_sd_deg", true);
  s.beta_offset_sd = value("beta_offset_sd_deg", true);
  s.alpha_backlash_max = value("alpha_backlash_max_deg", true);
  s.beta_backlash_max = value("beta_backlash_max_deg", true);
  return s;
}

// The drives' response: an acceleration limit and a time constant per joint, in (0, bound].
DriveDynamics read_dynamics(const StrictReader& r) {
  const json& d = r.root()["dynamics"];
  if (!d.is_object()) r.fail("dynamics", "expected an object");
  r.only_keys(d, "dynamics",
              {"alpha_max_acceleration_deg_s2", "beta_max_acceleration_deg_s2",
               "alpha_time_constant_s", "beta_time_constant_s"});
  // An acceleration under 1 deg/s² would take a joint minutes to reach its speed; a time
  // constant over a second is not a drive a planner's 0.05 s steps could run.
  auto acceleration = [&](const char* key) {
    const char* range = "must be 0 (unlimited) or lie in [1, 1e6] deg/s^2";
    const double v = r.optional_in(d, "dynamics", key, 0, 1e6, range);
    if (v > 0 && v < 1) r.fail(std::string("dynamics.") + key, range);
    return v * kRadPerDeg;
  };
  auto time_constant = [&](const char* key) {
    return r.optional_in(d, "dynamics", key, 0, 1, "must lie in [0, 1] s");
  };
  DriveDynamics out;
  out.alpha.max_acceleration = acceleration("alpha_max_acceleration_deg_s2");
  out.beta.max_acceleration = acceleration("beta_max_acceleration_deg_s2");
  out.alpha.time_constant_s = time_constant("alpha_time_constant_s");
  out.beta.time_constant_s = time_constant("beta_time_constant_s");
  return out;
}

// The driver's rule set; whole numbers where the driver counts (segments, steps).
// "bodies": [{"link", "frame", "source", "shapes": [{"box": [x0, x1, y0, y1, z0, z1]} |
// {"cylinder": [x, y, radius, z0, z1]} | {"hull": [[x, y, z], ...]}]}], mm in the link's frame.
std::vector<BodyLink> read_bodies(const StrictReader& r) {
  const json& all = r.root()["bodies"];
  if (!all.is_array() || all.empty() || all.size() > 16)
    r.fail("bodies", "expected an array of 1 to 16 links");
  std::vector<BodyLink> links;
  std::set<std::string> names;
  for (size_t k = 0; k < all.size(); ++k) {
    const json& item = all[k];
    const std::string path = "bodies[" + std::to_string(k) + "]";
    if (!item.is_object()) r.fail(path, "expected an object");
    r.only_keys(item, path, {"link", "frame", "source", "shapes"});
    BodyLink link;
    link.name = r.text(item, path, "link");
    if (link.name.empty() || !names.insert(link.name).second)
      r.fail(path + ".link", "empty or repeated link name '" + link.name + "'");
    const std::string frame = r.text(item, path, "frame");
    const BodyFrame frames[] = {BodyFrame::kBase, BodyFrame::kAlpha, BodyFrame::kBeta};
    const auto named = std::find_if(std::begin(frames), std::end(frames),
                                    [&](BodyFrame f) { return frame == body_frame_name(f); });
    if (named == std::end(frames))
      r.fail(path + ".frame", "expected \"base\", \"alpha\" or \"beta\"");
    link.frame = *named;
    link.source = r.text(item, path, "source");
    r.cited(link.source, path + ".source");
    const json& shapes = item.contains("shapes") ? item["shapes"] : json();
    if (!shapes.is_array() || shapes.empty() || shapes.size() > 64)
      r.fail(path + ".shapes", "expected an array of 1 to 64 shapes");
    for (size_t s = 0; s < shapes.size(); ++s) {
      const std::string at = path + ".shapes[" + std::to_string(s) + "]";
      const json& shape = shapes[s];
      if (!shape.is_object() || shape.size() != 1)
        r.fail(at, "expected one of {\"box\": [...]}, {\"cylinder\": [...]}, {\"hull\": [...]}");
      r.only_keys(shape, at, {"box", "cylinder", "hull"});
      const auto numbers = [&](const json& a, size_t count, const std::string& where) {
        if (!a.is_array() || a.size() != count)
          r.fail(where, "expected " + std::to_string(count) + " numbers");
        std::vector<double> v;
        for (const json& x : a) {
          if (!x.is_number() || !std::isfinite(x.get<double>()) || std::abs(x.get<double>()) > 1000)
            r.fail(where, "expected finite numbers of at most 1000 mm");
          v.push_back(x.get<double>());
        }
        return v;
      };
      BodyShape b;
      if (shape.contains("box")) {
        const std::vector<double> v = numbers(shape["box"], 6, at + ".box");
        if (!(v[0] < v[1] && v[2] < v[3] && v[4] < v[5]))
          r.fail(at + ".box", "expected [x0, x1, y0, y1, z0, z1] with x0 < x1, y0 < y1, z0 < z1");
        for (int c = 0; c < 8; ++c)
          b.points.emplace_back(v[c & 1], v[2 + ((c >> 1) & 1)], v[4 + ((c >> 2) & 1)]);
      } else if (shape.contains("cylinder")) {
        const std::vector<double> v = numbers(shape["cylinder"], 5, at + ".cylinder");
        if (!(v[2] > 0 && v[3] < v[4]))
          r.fail(at + ".cylinder", "expected [x, y, radius, z0, z1] with radius > 0, z0 < z1");
        b.kind = BodyShape::Kind::kCylinder;
        b.center = {v[0], v[1]};
        b.radius = v[2], b.z_min = v[3], b.z_max = v[4];
      } else {
        const json& pts = shape["hull"];
        if (!pts.is_array() || pts.size() < 4 || pts.size() > 64)
          r.fail(at + ".hull", "expected 4 to 64 points [x, y, z]");
        for (size_t p = 0; p < pts.size(); ++p) {
          const std::vector<double> v = numbers(pts[p], 3, at + ".hull[" + std::to_string(p) + "]");
          b.points.emplace_back(v[0], v[1], v[2]);
        }
        // A hull with no volume is no body: some four points must span space.
        double volume = 0;
        const Eigen::Vector3d& o = b.points[0];
        for (size_t i = 1; i < b.points.size(); ++i)
          for (size_t j = i + 1; j < b.points.size(); ++j)
            for (size_t q = j + 1; q < b.points.size(); ++q)
              volume = std::max(
                  volume, std::abs((b.points[i] - o).cross(b.points[j] - o).dot(b.points[q] - o)));
        if (!(volume > 1e-9)) r.fail(at + ".hull", "its points lie in one plane: no volume");
      }
      link.shapes.push_back(std::move(b));
    }
    links.push_back(std::move(link));
  }
  return links;
}

// DESI's firmware (docs/method.md, "DESI's move tables"): the numbers at the motor, as the
// firmware and DESI's posmodel count them, turned into radians and seconds at the joint.
DriveRules read_move_table_rules(const StrictReader& r, const Model& m) {
  const json& d = r.root()["drive"];
  r.only_keys(d, "drive",
              {"name", "kind", "gear_ratio", "cruise_motor_rpm", "cruise_step_motor_deg",
               "creep_step_motor_deg", "creep_speed_motor_deg_s", "ramp_motor_deg",
               "min_cruise_motor_deg", "max_rows", "max_pause_ms", "backlash_deg",
               "alpha_backlash_dir", "beta_backlash_dir", "final_creep"});
  const auto in = [&](const char* key, double lo, double hi) {
    const double v = r.number(d, "drive", key);
    if (!(v >= lo && v <= hi))
      r.fail(std::string("drive.") + key,
             "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  };
  const auto whole = [&](const char* key, double lo, double hi) {
    const double v = in(key, lo, hi);
    if (v != std::floor(v)) r.fail(std::string("drive.") + key, "must be a whole number");
    return static_cast<int>(v);
  };
  DriveRules rules;
  rules.name = r.text(d, "drive", "name");
  rules.kind = DriveRules::Kind::kMoveTable;
  rules.gear_ratio = in("gear_ratio", 1, 1e5);
  const double motor = kRadPerDeg / rules.gear_ratio;  // rad at the joint per motor degree
  rules.cruise_speed = in("cruise_motor_rpm", 1, 1e6) * 360.0 / 60.0 * motor;
  rules.cruise_step = in("cruise_step_motor_deg", 1e-3, 360) * motor;
  rules.creep_step = in("creep_step_motor_deg", 1e-4, 360) * motor;
  rules.creep_speed = in("creep_speed_motor_deg_s", 1e-3, 1e6) * motor;
  rules.ramp = in("ramp_motor_deg", 0, 1e5) * motor;
  rules.min_cruise = in("min_cruise_motor_deg", 0, 1e5) * motor;
  rules.max_rows = whole("max_rows", 3, 1e5);
  rules.max_pause_ms = whole("max_pause_ms", 1, 1e9);
  rules.backlash = in("backlash_deg", 0, 30) * kRadPerDeg;
  rules.backlash_dir[0] = whole("alpha_backlash_dir", -1, 1);
  rules.backlash_dir[1] = whole("beta_backlash_dir", -1, 1);
  for (int joint = 0; joint < 2; ++joint)
    if (rules.backlash_dir[joint] == 0)
      r.fail(joint ? "drive.beta_backlash_dir" : "drive.alpha_backlash_dir", "must be +1 or -1");
  if (!d.contains("final_creep") || !d["final_creep"].is_boolean())
    r.fail("drive.final_creep", "missing or not true/false");
  rules.final_creep = d["final_creep"].get<bool>();
  if (!(rules.creep_speed < rules.cruise_speed))
    r.fail("drive.creep_speed_motor_deg_s", "creep must be slower than cruise");
  // The firmware's cruise is the only speed a long move has: a joint the model holds slower
  // could not run a table the model's own check passes.
  for (const JointLimits* limits : {&m.alpha, &m.beta})
    if (rules.cruise_speed > limits->max_speed * (1 + 1e-9))
      r.fail("drive.cruise_motor_rpm",
             "cruise is " + std::to_string(rules.cruise_speed / kRadPerDeg) +
                 " deg/s at the joint, above the model's " +
                 (limits == &m.alpha ? "alpha" : "beta") + ".max_speed_deg_s " +
                 std::to_string(limits->max_speed / kRadPerDeg));
  return rules;
}

DriveRules read_drive(const StrictReader& r, const Model& m) {
  const json& d = r.root()["drive"];
  if (!d.is_object()) r.fail("drive", "expected an object");
  const std::string kind = d.contains("kind") ? r.text(d, "drive", "kind") : "segments";
  if (kind == "points") {
    r.only_keys(d, "drive", {"name", "kind", "max_error_deg"});
    DriveRules rules;
    rules.name = r.text(d, "drive", "name");
    rules.kind = DriveRules::Kind::kPoints;
    const double max_error_deg = r.number(d, "drive", "max_error_deg");
    if (!(max_error_deg >= 0 && max_error_deg <= 10))
      r.fail("drive.max_error_deg", "must lie in [0, 10] degrees");
    rules.max_error = max_error_deg * kRadPerDeg;
    return rules;
  }
  if (kind == "move-table") return read_move_table_rules(r, m);
  if (kind != "segments")
    r.fail("drive.kind", "expected \"segments\", \"points\" or \"move-table\"");
  r.only_keys(d, "drive",
              {"name", "kind", "segment_s", "max_segments", "min_steps", "max_steps",
               "max_step_change", "alpha_steps_per_rev", "beta_steps_per_rev"});
  const auto whole = [&](const char* key, double low) {
    const double v = r.number(d, "drive", key);
    if (v != std::floor(v) || v < low || v > 1e6)
      r.fail(std::string("drive.") + key,
             "must be a whole number in [" + std::to_string(static_cast<int>(low)) + ", 1e6]");
    return static_cast<int>(v);
  };
  DriveRules rules;
  rules.name = r.text(d, "drive", "name");
  rules.segment_s = r.number(d, "drive", "segment_s");
  if (!(rules.segment_s >= 1e-3 && rules.segment_s <= 10))
    r.fail("drive.segment_s", "must lie in [0.001, 10] s");
  rules.max_segments = whole("max_segments", 1);
  rules.min_steps = whole("min_steps", 1);
  rules.max_steps = whole("max_steps", 1);
  rules.max_step_change = whole("max_step_change", 1);
  rules.alpha_steps_per_rev = r.number(d, "drive", "alpha_steps_per_rev");
  rules.beta_steps_per_rev = r.number(d, "drive", "beta_steps_per_rev");
  for (auto [key, value] : {std::pair{"alpha_steps_per_rev", rules.alpha_steps_per_rev},
                            std::pair{"beta_steps_per_rev", rules.beta_steps_per_rev}})
    if (!(value >= 1 && value <= 1e9)) r.fail(std::string("drive.") + key, "must lie in [1, 1e9]");
  if (rules.min_steps > rules.max_steps) r.fail("drive.min_steps", "must not exceed max_steps");
  // A joint must be able to start from rest and stop again: some speed at or above its least
  // one, and within one change of rest.
  Model with = m;
  with.drive = rules;
  for (int joint = 0; joint < 2; ++joint) {
    const JointDrive j = joint_drive(with, joint);
    if (j.lo > std::min(j.hi, j.change))
      r.fail("drive", std::string(joint == 0 ? "alpha" : "beta") +
                          ": no speed both starts from rest and keeps the limits (least " +
                          std::to_string(j.lo) + " steps per segment, most " +
                          std::to_string(j.hi) + ", change " + std::to_string(j.change) + ")");
  }
  return rules;
}

}  // namespace

double Model::reach_mm() const {
  return reach_mm(alpha_length_mm);
}

double Model::reach_mm(double alpha_length) const {
  double reach = 0;
  for (const EnvelopeLayer& layer : layers)
    reach = std::max(reach, alpha_length + std::max(std::abs(layer.s0_mm), std::abs(layer.s1_mm)) +
                                layer.radius_mm);
  return reach;
}

double Model::patrol_inner_mm() const {
  return std::abs(beta_length_mm - alpha_length_mm);
}
double Model::patrol_outer_mm() const {
  return beta_length_mm + alpha_length_mm;
}

Model parse_model(const std::string& json_text, const std::string& origin) {
  json root;
  try {
    root = json::parse(json_text);
  } catch (const json::exception& e) {
    // Not only parse_error: a number such as 1e999 throws out_of_range (found by test_bad_input).
    throw InputError(origin, 0, std::string("not valid JSON: ") + e.what());
  }
  StrictReader r(root, origin);
  r.only_keys(root, "",
              {"format",
               "name",
               "description",
               "sources",
               "alpha_length_mm",
               "beta_length_mm",
               "alpha",
               "beta",
               "instrument_alpha_offset_deg",
               "instrument_beta_offset_deg",
               "instrument_alpha_sign",
               "instrument_beta_sign",
               "max_relative_speed_change",
               "positioning_tolerance_mm",
               "min_fiber_separation_mm",
               "pitch_mm",
               "envelope",
               "drive",
               "as_built",
               "dynamics",
               "bodies"});
  if (r.text(root, "", "format") != "fibertwin-model/1")
    r.fail("format", "expected \"fibertwin-model/1\"");

  Model m;
  m.name = r.text(root, "", "name");
  m.description = root.contains("description") ? r.text(root, "", "description") : "";
  m.alpha_length_mm = r.number(root, "", "alpha_length_mm");
  m.beta_length_mm = r.number(root, "", "beta_length_mm");
  if (!(m.alpha_length_mm > 0)) r.fail("alpha_length_mm", "must be positive");
  if (!(m.beta_length_mm > 0)) r.fail("beta_length_mm", "must be positive");
  if (m.alpha_length_mm > 1000 || m.beta_length_mm > 1000)
    r.fail("beta_length_mm", "arms over a metre long: lengths are in millimetres");
  m.alpha = read_joint(r, "alpha");
  m.beta = read_joint(r, "beta");
  m.instrument_alpha_offset_deg = r.number(root, "", "instrument_alpha_offset_deg");
  m.instrument_beta_offset_deg = r.number(root, "", "instrument_beta_offset_deg");
  for (auto [key, sign] : {std::pair{"instrument_alpha_sign", &m.instrument_alpha_sign},
                           std::pair{"instrument_beta_sign", &m.instrument_beta_sign}}) {
    if (!root.contains(key)) continue;
    *sign = r.number(root, "", key);
    if (*sign != 1 && *sign != -1) r.fail(key, "must be 1 or -1");
  }
  m.max_relative_speed_change = r.number(root, "", "max_relative_speed_change");
  m.positioning_tolerance_mm = r.number(root, "", "positioning_tolerance_mm");
  m.min_fiber_separation_mm = r.number(root, "", "min_fiber_separation_mm");
  m.pitch_mm = r.number(root, "", "pitch_mm");
  if (m.max_relative_speed_change < 0) r.fail("max_relative_speed_change", "must be >= 0");
  if (!(m.positioning_tolerance_mm > 0)) r.fail("positioning_tolerance_mm", "must be positive");
  if (m.min_fiber_separation_mm < 0) r.fail("min_fiber_separation_mm", "must be >= 0");
  if (!(m.pitch_mm > 0)) r.fail("pitch_mm", "must be positive");

  if (!root.contains("envelope") || !root["envelope"].is_array() || root["envelope"].empty())
    r.fail("envelope", "missing or not a non-empty array of layers");
  std::set<std::string> names;
  for (size_t k = 0; k < root["envelope"].size(); ++k) {
    const json& item = root["envelope"][k];
    const std::string path = "envelope[" + std::to_string(k) + "]";
    if (!item.is_object()) r.fail(path, "expected an object");
    r.only_keys(item, path, {"layer", "s0_mm", "s1_mm", "radius_mm", "z_min_mm", "z_max_mm"});
    EnvelopeLayer layer;
    layer.name = r.text(item, path, "layer");
    layer.s0_mm = r.number(item, path, "s0_mm");
    layer.s1_mm = r.number(item, path, "s1_mm");
    layer.radius_mm = r.number(item, path, "radius_mm");
    layer.z_min_mm = r.number(item, path, "z_min_mm");
    layer.z_max_mm = r.number(item, path, "z_max_mm");
    if (!names.insert(layer.name).second)
      r.fail(path + ".layer", "duplicate layer '" + layer.name + "'");
    if (!(layer.s0_mm <= layer.s1_mm)) r.fail(path + ".s1_mm", "must be >= s0_mm");
    if (!(layer.radius_mm > 0)) r.fail(path + ".radius_mm", "must be positive");
    if (!(layer.z_min_mm < layer.z_max_mm)) r.fail(path + ".z_max_mm", "must be above z_min_mm");
    m.layers.push_back(layer);
  }
  if (root.contains("drive")) m.drive = read_drive(r, m);
  if (root.contains("as_built")) m.as_built = read_as_built(r);
  if (root.contains("dynamics")) m.dynamics = read_dynamics(r);
  // A stepper's drive stands on whole motor steps: those of the driver's rule set, where it has
  // one in steps.
  if (m.dynamics && m.drive && m.drive->kind == DriveRules::Kind::kSegments) {
    m.dynamics->alpha.step = 2 * std::numbers::pi / m.drive->alpha_steps_per_rev;
    m.dynamics->beta.step = 2 * std::numbers::pi / m.drive->beta_steps_per_rev;
  }
  if (root.contains("bodies")) m.bodies = read_bodies(r);
  return m;
}

BuildSpread load_build_spread(const std::string& path) {
  // A spread file is a few hundred bytes; 1 MiB keeps a wrong file from filling memory.
  const std::string text = read_input_file(path, std::size_t{1} << 20);
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(path, 0, std::string("not valid JSON: ") + e.what());
  }
  StrictReader r(root, path);
  r.only_keys(root, "", {"format", "description", "sources", "as_built"});
  if (r.text(root, "", "format") != "fibertwin-build-spread/1")
    r.fail("format", "expected \"fibertwin-build-spread/1\"");
  if (!root.contains("as_built")) r.fail("as_built", "missing");
  return read_as_built(r);
}

std::vector<std::string> builtin_model_names() {
  std::vector<std::string> names;
  for (const BuiltinModel& b : builtin_models()) names.push_back(b.name);
  return names;
}

Model load_model(const std::string& name_or_path) {
  for (const BuiltinModel& b : builtin_models())
    if (name_or_path == b.name) return parse_model(b.json, "built-in model '" + b.name + "'");
  // Not opened to probe it: opening a FIFO for reading waits for a writer.
  std::error_code ec;
  if (!std::filesystem::exists(name_or_path, ec)) {
    std::string names;
    for (const std::string& n : builtin_model_names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError(name_or_path, 0,
                     "cannot open the model file (built-in models are: " + names + ")");
  }
  // A model is a few KiB: 16 MiB is generous and keeps a wrong file from filling memory.
  return parse_model(read_input_file(name_or_path, std::size_t{16} << 20), name_or_path);
}

}  // namespace fibertwin
