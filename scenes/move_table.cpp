#include "scenes/move_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "models/drive.h"
#include "models/error.h"
#include "models/input_file.h"
#include "scenes/atomic_file.h"
#include "scenes/internal/json_lines.h"
#include "scenes/scene.h"

namespace fibertwin {

namespace {

constexpr const char* kFormat = "fibertwin-move-table/1";
constexpr const char* kSteps[2] = {"motor_steps_T", "motor_steps_P"};
constexpr const char* kMode[2] = {"speed_mode_T", "speed_mode_P"};
// What the file's six decimals of degrees and microseconds may cost a range or a time.
constexpr double kAngleSlack = 2e-6 * kRadPerDeg;
constexpr double kTimeSlack = 2e-6;
// Steps of one row: more than any joint turns (a DESI joint's 390 degrees are 40000 cruise
// steps, 1.3e6 creep steps).
constexpr int kMaxSteps = 100000000;

}  // namespace

AxisMotion axis_motion(const DriveRules& rules, const MoveTable::Axis& axis) {
  AxisMotion m;
  if (axis.steps == 0) return m;
  const double sign = axis.steps > 0 ? 1 : -1;
  if (axis.cruise) {
    // posmodel's motor_true_move: the steps at cruise plus a ramp up and a ramp down, each
    // taking twice its distance's time at cruise.
    m.distance = axis.steps * rules.cruise_step + 2 * sign * rules.ramp;
    m.time_s = (std::abs(axis.steps) * rules.cruise_step + 4 * rules.ramp) / rules.cruise_speed;
  } else {
    m.distance = axis.steps * rules.creep_step;
    m.time_s = std::abs(m.distance) / rules.creep_speed;
  }
  return m;
}

double axis_turned(const DriveRules& rules, const MoveTable::Axis& axis, double tau) {
  const AxisMotion m = axis_motion(rules, axis);
  if (tau <= 0 || m.time_s == 0) return 0;
  if (tau >= m.time_s) return m.distance;
  const double sign = axis.steps > 0 ? 1 : -1;
  if (!axis.cruise) return sign * rules.creep_speed * tau;
  const double v = rules.cruise_speed;
  const double ramp_s = 2 * rules.ramp / v;
  const double cruise_s = m.time_s - 2 * ramp_s;
  const double a = v / ramp_s;
  if (tau < ramp_s) return sign * 0.5 * a * tau * tau;
  if (tau < ramp_s + cruise_s) return sign * (rules.ramp + v * (tau - ramp_s));
  const double left = m.time_s - tau;  // the ramp down, the ramp up played backwards
  return m.distance - sign * 0.5 * a * left * left;
}

double row_move_time(const DriveRules& rules, const MoveTable::Row& row) {
  return std::max(axis_motion(rules, row.axis[0]).time_s, axis_motion(rules, row.axis[1]).time_s);
}

MoveTable::Axis axis_for(const DriveRules& rules, double distance, bool allow_cruise) {
  MoveTable::Axis axis;
  const double sign = distance >= 0 ? 1 : -1;
  if (allow_cruise && std::abs(distance) > 2 * rules.ramp + rules.min_cruise) {
    axis.cruise = true;
    axis.steps =
        static_cast<int>(std::lround((distance - 2 * sign * rules.ramp) / rules.cruise_step));
  } else {
    axis.steps = static_cast<int>(std::lround(distance / rules.creep_step));
  }
  return axis;
}

Trajectory move_table_trajectory(const MoveTable& table, const Scene& scene,
                                 const std::string& origin) {
  FIBERTWIN_DEMAND(scene.model.drive && scene.model.drive->kind == DriveRules::Kind::kMoveTable,
                   "move_table_trajectory: the model has no move-table rule set");
  const DriveRules& rules = *scene.model.drive;
  const size_t n = scene.layout.positioners.size();
  std::map<int, const MoveTable::Unit*> by_id;
  for (const MoveTable::Unit& u : table.units) by_id[u.id] = &u;
  std::vector<const MoveTable::Unit*> unit(n, nullptr);
  double end = 0;
  for (size_t i = 0; i < n; ++i) {
    const LayoutEntry& p = scene.layout.positioners[i];
    const auto it = by_id.find(p.id);
    if (it == by_id.end()) {
      if (p.obstacle_radius) continue;
      throw InputError(
          origin, 0,
          "positioner " + std::to_string(p.id) + " of " + scene.layout.origin + " has no table");
    }
    unit[i] = it->second;
    double t = 0;
    for (const MoveTable::Row& row : unit[i]->rows)
      t += row_move_time(rules, row) + 1e-3 * row.pause_ms;
    if (!(t <= kMaxMoveTableS)) {
      char what[160];
      std::snprintf(what, sizeof what,
                    "positioner %d's table runs %.1f s, more than the %.0f s a "
                    "replay takes",
                    p.id, t, kMaxMoveTableS);
      throw InputError(origin, 0, what);
    }
    end = std::max(end, t);
  }
  Trajectory tr;
  tr.positioners = n;
  const int last = static_cast<int>(std::ceil(end / kMoveTableSampleS - 1e-9));
  for (int k = 0; k <= last; ++k) tr.times.push_back(k * kMoveTableSampleS);
  tr.alpha.resize(tr.times.size() * n);
  tr.beta.resize(tr.times.size() * n);
  for (size_t i = 0; i < n; ++i) {
    JointPose q = unit[i] ? unit[i]->start : scene.start[i];
    size_t row = 0;
    double row_start = 0;
    for (size_t k = 0; k < tr.times.size(); ++k) {
      const double t = tr.times[k];
      // Past every row whose move and pause have ended by t: its whole turn is made.
      while (unit[i] && row < unit[i]->rows.size()) {
        const MoveTable::Row& r = unit[i]->rows[row];
        const double row_end = row_start + row_move_time(rules, r) + 1e-3 * r.pause_ms;
        if (row_end > t) break;
        q.alpha += axis_motion(rules, r.axis[0]).distance;
        q.beta += axis_motion(rules, r.axis[1]).distance;
        row_start = row_end;
        ++row;
      }
      JointPose at = q;
      if (unit[i] && row < unit[i]->rows.size()) {
        const MoveTable::Row& r = unit[i]->rows[row];
        at.alpha += axis_turned(rules, r.axis[0], t - row_start);
        at.beta += axis_turned(rules, r.axis[1], t - row_start);
      }
      tr.alpha[k * n + i] = at.alpha;
      tr.beta[k * n + i] = at.beta;
    }
  }
  return tr;
}

std::vector<WaveformViolation> move_table_violations(const Scene& scene, const MoveTable& table) {
  FIBERTWIN_DEMAND(scene.model.drive && scene.model.drive->kind == DriveRules::Kind::kMoveTable,
                   "move_table_violations: the model has no move-table rule set");
  const DriveRules& rules = *scene.model.drive;
  std::vector<WaveformViolation> v;
  const auto add = [&](int id, int joint, size_t row, double t, std::string rule, double value,
                       double limit) {
    v.push_back({id, joint, static_cast<long>(row), t, std::move(rule), value, limit, "row"});
  };
  if (table.rules != rules.name || table.model != scene.model.name) {
    add(0, 0, 0, 0,
        "rule set '" + table.rules + "' of model '" + table.model + "' is not the model's '" +
            rules.name + "' of '" + scene.model.name + "'",
        0, 0);
    return v;
  }
  std::map<int, size_t> index;
  for (size_t i = 0; i < scene.layout.positioners.size(); ++i)
    index[scene.layout.positioners[i].id] = i;
  std::set<int> seen;
  for (const MoveTable::Unit& u : table.units) {
    const auto it = index.find(u.id);
    if (it == index.end()) {
      add(u.id, 0, 0, 0, "not a positioner of " + scene.layout.origin, 0, 0);
      continue;
    }
    seen.insert(u.id);
    const size_t i = it->second;
    const Arm& arm = scene.arms[i];
    if (u.rows.size() > static_cast<size_t>(rules.max_rows))
      add(u.id, 0, u.rows.size() - 1, 0, "max rows", static_cast<double>(u.rows.size()),
          rules.max_rows);
    double q[2] = {u.start.alpha, u.start.beta};
    const double start[2] = {scene.start[i].alpha, scene.start[i].beta};
    for (int joint = 0; joint < 2; ++joint)
      if (std::abs(q[joint] - start[joint]) > kAngleSlack)
        add(u.id, joint, 0, 0, "start pose", q[joint] / kRadPerDeg, start[joint] / kRadPerDeg);
    double t = 0;
    for (size_t r = 0; r < u.rows.size(); ++r) {
      const MoveTable::Row& row = u.rows[r];
      if (row.pause_ms < 0 || row.pause_ms > rules.max_pause_ms)
        add(u.id, 0, r, t, "pause", static_cast<double>(row.pause_ms), rules.max_pause_ms);
      for (int joint = 0; joint < 2; ++joint) {
        const MoveTable::Axis& a = row.axis[joint];
        // posmodel cruises only past two ramps and min_cruise: a shorter cruise row is one the
        // software would never have written, and the firmware's ramps would not fit it.
        if (a.cruise && a.steps != 0 && std::abs(a.steps) * rules.cruise_step <= rules.min_cruise)
          add(u.id, joint, r, t, "cruise too short (motor degrees)",
              std::abs(a.steps) * rules.cruise_step * rules.gear_ratio / kRadPerDeg,
              rules.min_cruise * rules.gear_ratio / kRadPerDeg);
        q[joint] += axis_motion(rules, a).distance;
        const JointLimits& limits = joint == 0 ? arm.alpha : arm.beta;
        if (q[joint] < limits.min - kAngleSlack)
          add(u.id, joint, r, t, "range", q[joint] / kRadPerDeg, limits.min / kRadPerDeg);
        if (q[joint] > limits.max + kAngleSlack)
          add(u.id, joint, r, t, "range", q[joint] / kRadPerDeg, limits.max / kRadPerDeg);
      }
      if (r < u.move_time.size() &&
          std::abs(u.move_time[r] - row_move_time(rules, row)) > kTimeSlack)
        add(u.id, 0, r, t, "move time (the rule set's firmware gives another)", u.move_time[r],
            row_move_time(rules, row));
      t += row_move_time(rules, row) + 1e-3 * row.pause_ms;
    }
  }
  for (const LayoutEntry& p : scene.layout.positioners)
    if (!p.obstacle_radius && !seen.count(p.id)) add(p.id, 0, 0, 0, "missing from the file", 0, 0);
  return v;
}

void write_move_table(const std::string& path, const MoveTable& table, const DriveRules& rules) {
  std::vector<const MoveTable::Unit*> order;
  for (const MoveTable::Unit& u : table.units) order.push_back(&u);
  std::sort(order.begin(), order.end(),
            [](const MoveTable::Unit* a, const MoveTable::Unit* b) { return a->id < b->id; });
  write_file_atomically(path, [&](std::ostream& out) {
    const nlohmann::json head = {
        {"format", kFormat}, {"rules", table.rules}, {"model", table.model}};
    std::string text = head.dump();
    text.pop_back();  // the closing brace: the positioners follow, one per line
    out << text << ",\n\"positioners\": [\n";
    for (size_t k = 0; k < order.size(); ++k) {
      const MoveTable::Unit& u = *order[k];
      char buf[96];
      std::snprintf(buf, sizeof buf, "{\"id\": %d, \"start_deg\": [%.6f, %.6f], \"nrows\": %zu",
                    u.id, u.start.alpha / kRadPerDeg, u.start.beta / kRadPerDeg, u.rows.size());
      out << buf;
      for (int joint = 0; joint < 2; ++joint) {
        out << ", \"" << kSteps[joint] << "\": [";
        for (size_t r = 0; r < u.rows.size(); ++r)
          out << (r ? ", " : "") << u.rows[r].axis[joint].steps;
        out << "], \"" << kMode[joint] << "\": [";
        for (size_t r = 0; r < u.rows.size(); ++r)
          out << (r ? ", " : "") << (u.rows[r].axis[joint].cruise ? "\"cruise\"" : "\"creep\"");
        out << "]";
      }
      out << ", \"move_time\": [";
      for (size_t r = 0; r < u.rows.size(); ++r) {
        std::snprintf(buf, sizeof buf, "%s%.6f", r ? ", " : "", row_move_time(rules, u.rows[r]));
        out << buf;
      }
      out << "], \"postpause\": [";
      for (size_t r = 0; r < u.rows.size(); ++r) out << (r ? ", " : "") << u.rows[r].pause_ms;
      out << (k + 1 < order.size() ? "]},\n" : "]}\n");
    }
    out << "]}\n";
  });
}

bool is_move_table_file(const std::string& path) {
  return json_file_has_format(path, kFormat);
}

MoveTable read_move_table(const std::string& path) {
  const std::string text = read_input_file(path);
  const nlohmann::json root = parse_json_text(text, path);
  const auto fail = [&](long line, const std::string& field, const std::string& what) {
    throw InputError(path, line, "field '" + field + "': " + what);
  };
  if (!root.is_object()) fail(1, "", "a move table is a JSON object");
  const auto text_field = [&](const char* key) {
    if (!root.contains(key) || !root[key].is_string()) fail(0, key, "missing or not a string");
    return root[key].get<std::string>();
  };
  if (text_field("format") != kFormat)
    fail(0, "format", std::string("expected \"") + kFormat + "\"");
  MoveTable table;
  table.rules = text_field("rules");
  table.model = text_field("model");
  if (!root.contains("positioners") || !root["positioners"].is_array())
    fail(0, "positioners", "missing or not an array");
  std::set<int> seen;
  for (size_t k = 0; k < root["positioners"].size(); ++k) {
    const nlohmann::json& p = root["positioners"][k];
    const long line = array_object_line(text, k);
    const std::string field = "positioners[" + std::to_string(k) + "].";
    if (!p.is_object()) fail(line, field, "expected an object");
    const auto whole = [&](const nlohmann::json& x, const std::string& at, long long lo,
                           long long hi) {
      if (!x.is_number_integer() || x.get<long long>() < lo || x.get<long long>() > hi)
        fail(line, at,
             "not a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return x.get<long long>();
    };
    MoveTable::Unit u;
    if (!p.contains("id")) fail(line, field + "id", "missing");
    u.id = static_cast<int>(whole(p["id"], field + "id", -1000000000, 1000000000));
    if (!seen.insert(u.id).second) fail(line, field + "id", "duplicate id " + std::to_string(u.id));
    const nlohmann::json& s = p.contains("start_deg") ? p["start_deg"] : nlohmann::json();
    if (!s.is_array() || s.size() != 2 || !s[0].is_number() || !s[1].is_number() ||
        !std::isfinite(s[0].get<double>()) || !std::isfinite(s[1].get<double>()) ||
        std::abs(s[0].get<double>()) > 1e4 || std::abs(s[1].get<double>()) > 1e4)
      fail(line, field + "start_deg", "expected [alpha, beta] in degrees within +-1e4");
    u.start = {s[0].get<double>() * kRadPerDeg, s[1].get<double>() * kRadPerDeg};
    if (!p.contains("nrows")) fail(line, field + "nrows", "missing");
    const auto rows = static_cast<size_t>(whole(p["nrows"], field + "nrows", 0, 100000));
    u.rows.resize(rows);
    const auto list = [&](const char* key) -> const nlohmann::json& {
      if (!p.contains(key) || !p[key].is_array() || p[key].size() != rows)
        fail(line, field + key, "missing or not an array of nrows (" + std::to_string(rows) + ")");
      return p[key];
    };
    for (int joint = 0; joint < 2; ++joint) {
      const nlohmann::json& steps = list(kSteps[joint]);
      const nlohmann::json& modes = list(kMode[joint]);
      for (size_t r = 0; r < rows; ++r) {
        const std::string at = std::string(kSteps[joint]) + "[" + std::to_string(r) + "]";
        u.rows[r].axis[joint].steps =
            static_cast<int>(whole(steps[r], field + at, -kMaxSteps, kMaxSteps));
        const nlohmann::json& m = modes[r];
        if (!m.is_string() || (m != "cruise" && m != "creep"))
          fail(line, field + kMode[joint] + "[" + std::to_string(r) + "]",
               "expected \"cruise\" or \"creep\"");
        u.rows[r].axis[joint].cruise = m == "cruise";
      }
    }
    const nlohmann::json& times = list("move_time");
    const nlohmann::json& pauses = list("postpause");
    for (size_t r = 0; r < rows; ++r) {
      if (!times[r].is_number() || !std::isfinite(times[r].get<double>()))
        fail(line, field + "move_time[" + std::to_string(r) + "]", "not a finite number");
      u.rows[r].pause_ms = static_cast<int>(
          whole(pauses[r], field + "postpause[" + std::to_string(r) + "]", 0, 1000000000));
    }
    // The times are the rows' own (what DESI's hardware table carries beside the steps); one
    // that differs was made for other firmware numbers than the model's.
    u.move_time.reserve(rows);
    for (size_t r = 0; r < rows; ++r) u.move_time.push_back(times[r].get<double>());
    table.units.push_back(std::move(u));
  }
  return table;
}

}  // namespace fibertwin
