#include "scenes/scene.h"

#include <cmath>
#include <map>
#include <numbers>

#include "models/error.h"
#include "models/units.h"
#include "scenes/atomic_file.h"
#include "scenes/desi.h"
#include "scenes/format.h"
#include "scenes/internal/csv.h"
#include "scenes/moons.h"
#include "scenes/pfs.h"
#include "scenes/sdssv.h"
#include "scenes/validate.h"

namespace fibertwin {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int read_id(const csv::Table& t, const csv::Row& row, int col) {
  const long id = t.integer(row, col);
  if (id < 0 || id > 100000000)
    throw InputError(t.origin(), row.line,
                     "column 'id': " + std::to_string(id) + " is out of range");
  return static_cast<int>(id);
}

// read_id, refusing an id met on an earlier row; `repeat` says what a repeat is.
int read_unique_id(const csv::Table& t, const csv::Row& row, int col, std::map<int, long>& seen,
                   const std::string& repeat) {
  const int id = read_id(t, row, col);
  if (auto [it, fresh] = seen.emplace(id, row.line); !fresh)
    throw InputError(
        t.origin(), row.line,
        repeat + " " + std::to_string(id) + " (first on line " + std::to_string(it->second) + ")");
  return id;
}
// Applies a unit's measured geometry to the model's arm; a length must be positive and a range
// non-empty (and keep the speeds of the model: only the hard stops are per unit).
void apply_overrides(const std::string& origin, const LayoutEntry& e, const Model& model,
                     Arm& arm) {
  const std::string who = "positioner " + std::to_string(e.id) + ": ";
  auto length = [&](const std::optional<double>& v, double& into, const char* column) {
    if (!v) return;
    if (!(*v > 0 && *v < 1000))
      throw InputError(origin, e.line,
                       who + column + " " + fixed(*v, 4) + " mm: expected a length in (0, 1000)");
    into = *v;
  };
  length(e.arm.alpha_length, arm.l1, "alpha_length_mm");
  length(e.arm.beta_length, arm.l2, "beta_length_mm");
  auto range = [&](const std::optional<double>& lo, const std::optional<double>& hi, JointLimits& j,
                   const char* joint) {
    if (lo) j.min = *lo;
    if (hi) j.max = *hi;
    if (!(j.min < j.max) || j.max - j.min > 4 * std::numbers::pi + 1e-9)
      throw InputError(origin, e.line,
                       who + joint + " range [" + fixed(j.min / kRadPerDeg, 3) + ", " +
                           fixed(j.max / kRadPerDeg, 3) +
                           "] deg: expected min < max and at most 720 deg of travel (" + joint +
                           "_min_deg/" + joint + "_max_deg with model '" + model.name + "')");
  };
  range(e.arm.alpha_min, e.arm.alpha_max, arm.alpha, "alpha");
  range(e.arm.beta_min, e.arm.beta_max, arm.beta, "beta");
}
}  // namespace

Arm layout_arm(const Model& model, const LayoutEntry& e, const std::string& origin) {
  Arm arm = make_arm(model, e.base, e.orient);
  apply_overrides(origin, e, model, arm);
  arm.keep_out = e.keep_out;
  if (e.obstacle_radius) {
    arm.l1 = arm.l2 = 0;
    arm.fixed_radius = *e.obstacle_radius;
  }
  return arm;
}

Layout read_layout(const std::string& path) {
  const csv::Table t = csv::Table::read(path);
  const int c_id = t.column("id", true), c_x = t.column("x_mm", true), c_y = t.column("y_mm", true);
  const int c_a = t.column("alpha_deg", false), c_b = t.column("beta_deg", false);
  const int c_o = t.column("orient_deg", false), c_e = t.column("enabled", false);
  const int c_r = t.column("obstacle_radius_mm", false);
  const int c_k[3] = {t.column("keep_out_from_deg", false), t.column("keep_out_to_deg", false),
                      t.column("keep_out_beta_min_deg", false)};
  if ((c_k[0] < 0) != (c_k[1] < 0) || (c_k[0] < 0) != (c_k[2] < 0))
    throw InputError(path, t.header_line(),
                     "give all three of 'keep_out_from_deg', 'keep_out_to_deg' and "
                     "'keep_out_beta_min_deg', or none");
  // Per-unit arm overrides: a column may be absent, a cell empty (the model's value).
  struct OverrideColumn {
    const char* name;
    std::optional<double> ArmOverrides::*field;
    double scale;
  };
  const OverrideColumn override_columns[] = {
      {"alpha_length_mm", &ArmOverrides::alpha_length, 1.0},
      {"beta_length_mm", &ArmOverrides::beta_length, 1.0},
      {"alpha_min_deg", &ArmOverrides::alpha_min, kRadPerDeg},
      {"alpha_max_deg", &ArmOverrides::alpha_max, kRadPerDeg},
      {"beta_min_deg", &ArmOverrides::beta_min, kRadPerDeg},
      {"beta_max_deg", &ArmOverrides::beta_max, kRadPerDeg}};
  std::vector<std::pair<int, const OverrideColumn*>> overrides;
  for (const OverrideColumn& c : override_columns)
    if (const int k = t.column(c.name, false); k >= 0) overrides.emplace_back(k, &c);
  if ((c_a < 0) != (c_b < 0))
    throw InputError(path, t.header_line(), "give both 'alpha_deg' and 'beta_deg', or neither");
  Layout layout;
  layout.origin = path;
  std::map<int, long> seen;
  for (const csv::Row& row : t.rows()) {
    LayoutEntry e;
    e.line = row.line;
    e.id = read_unique_id(t, row, c_id, seen, "duplicate id");
    e.base = Vec2(t.number(row, c_x), t.number(row, c_y));
    // Both angle cells empty: the model's datum (what write_layout writes for it).
    if (c_a >= 0 && !(t.text(row, c_a).empty() && t.text(row, c_b).empty()))
      e.start = JointPose{t.number(row, c_a) * kRadPerDeg, t.number(row, c_b) * kRadPerDeg};
    if (c_o >= 0) e.orient = t.number(row, c_o) * kRadPerDeg;
    if (c_e >= 0) {
      const std::string& v = t.text(row, c_e);
      if (v != "0" && v != "1")
        throw InputError(path, row.line, "column 'enabled': expected 1 or 0, got '" + v + "'");
      e.enabled = v == "1";
    }
    for (const auto& [k, c] : overrides)
      if (!t.text(row, k).empty()) e.arm.*(c->field) = t.number(row, k) * c->scale;
    if (c_k[0] >= 0) {
      const int empty =
          t.text(row, c_k[0]).empty() + t.text(row, c_k[1]).empty() + t.text(row, c_k[2]).empty();
      if (empty != 0 && empty != 3)
        throw InputError(path, row.line,
                         "columns 'keep_out_*': give all three cells of a keep-out, or none");
      if (empty == 0)
        e.keep_out = KeepOut{t.number(row, c_k[0]) * kRadPerDeg, t.number(row, c_k[1]) * kRadPerDeg,
                             t.number(row, c_k[2]) * kRadPerDeg};
    }
    if (c_r >= 0 && !t.text(row, c_r).empty()) {
      e.obstacle_radius = t.number(row, c_r);
      if (!(*e.obstacle_radius > 0 && *e.obstacle_radius < 1000))
        throw InputError(path, row.line,
                         "column 'obstacle_radius_mm': " + fixed(*e.obstacle_radius, 4) +
                             " mm: expected a radius in (0, 1000)");
      if (c_e >= 0 && e.enabled)
        throw InputError(path, row.line,
                         "column 'enabled': a fixed obstacle (obstacle_radius_mm given) never "
                         "moves: expected 0");
      e.enabled = false;
    }
    layout.positioners.push_back(e);
  }
  if (layout.positioners.empty()) throw InputError(path, 0, "the layout has no positioners");
  return layout;
}

TargetSet read_targets(const std::string& path) {
  const csv::Table t = csv::Table::read(path);
  const int c_id = t.column("id", true), c_x = t.column("x_mm", true), c_y = t.column("y_mm", true);
  const int c_p = t.column("parity", false), c_pr = t.column("priority", false);
  TargetSet set;
  set.origin = path;
  std::map<int, long> seen;
  for (const csv::Row& row : t.rows()) {
    Target target;
    target.line = row.line;
    target.id = read_unique_id(t, row, c_id, seen, "a second target for id");
    target.position = Vec2(t.number(row, c_x), t.number(row, c_y));
    if (c_p >= 0) {
      const std::string& p = t.text(row, c_p);
      if (p == "R")
        target.parity = Parity::kR;
      else if (p == "L")
        target.parity = Parity::kL;
      else if (!p.empty())
        throw InputError(path, row.line,
                         "column 'parity': expected L, R or empty, got '" + p + "'");
    }
    if (c_pr >= 0) target.priority = t.number(row, c_pr);
    set.targets.push_back(target);
  }
  return set;
}

void write_layout(const std::string& path, const Layout& layout) {
  bool any_override = false;
  for (const LayoutEntry& e : layout.positioners)
    any_override = any_override || e.arm.alpha_length || e.arm.beta_length || e.arm.alpha_min ||
                   e.arm.alpha_max || e.arm.beta_min || e.arm.beta_max;
  bool any_obstacle = false, any_keep_out = false;
  for (const LayoutEntry& e : layout.positioners) {
    any_obstacle = any_obstacle || e.obstacle_radius;
    any_keep_out = any_keep_out || e.keep_out;
  }
  auto cell = [](const std::optional<double>& v, double scale) {
    std::string c(1, ',');
    if (v) c.append(fixed(*v / scale, 6));
    return c;
  };
  write_file_atomically(path, [&](std::ostream& out) {
    out << "id,x_mm,y_mm,alpha_deg,beta_deg,orient_deg,enabled";
    if (any_override)
      out << ",alpha_length_mm,beta_length_mm,alpha_min_deg,alpha_max_deg,beta_min_deg,beta_max_"
             "deg";
    if (any_obstacle) out << ",obstacle_radius_mm";
    if (any_keep_out) out << ",keep_out_from_deg,keep_out_to_deg,keep_out_beta_min_deg";
    out << '\n';
    for (const LayoutEntry& e : layout.positioners) {
      out << e.id << ',' << fixed(e.base.x(), 6) << ',' << fixed(e.base.y(), 6) << ',';
      if (e.start)
        out << fixed(e.start->alpha / kRadPerDeg, 6) << ',' << fixed(e.start->beta / kRadPerDeg, 6);
      else
        out << ',';
      out << ',' << fixed(e.orient / kRadPerDeg, 6) << ',' << (e.enabled ? 1 : 0);
      if (any_override)
        out << cell(e.arm.alpha_length, 1) << cell(e.arm.beta_length, 1)
            << cell(e.arm.alpha_min, kRadPerDeg) << cell(e.arm.alpha_max, kRadPerDeg)
            << cell(e.arm.beta_min, kRadPerDeg) << cell(e.arm.beta_max, kRadPerDeg);
      if (any_obstacle) out << cell(e.obstacle_radius, 1);
      if (any_keep_out) {
        auto part = [&](double KeepOut::*field) {
          return e.keep_out ? std::optional<double>((*e.keep_out).*field) : std::nullopt;
        };
        out << cell(part(&KeepOut::from), kRadPerDeg) << cell(part(&KeepOut::to), kRadPerDeg)
            << cell(part(&KeepOut::beta_min), kRadPerDeg);
      }
      out << '\n';
    }
  });
}

void write_targets(const std::string& path, const TargetSet& targets) {
  write_file_atomically(path, [&](std::ostream& out) {
    out << "id,x_mm,y_mm,parity,priority\n";
    for (const Target& t : targets.targets) {
      out << t.id << ',' << fixed(t.position.x(), 6) << ',' << fixed(t.position.y(), 6) << ','
          << (t.parity ? std::string(1, parity_letter(*t.parity)) : std::string()) << ','
          << fixed(t.priority, 3) << '\n';
    }
  });
}

Scene make_scene(Model model, Layout layout, TargetSet targets, std::string name,
                 bool skip_invalid) {
  Scene s;
  s.name = std::move(name);
  check_layout_units(layout, model);
  auto where = [](const std::string& file, long line) { return file + ":" + std::to_string(line); };
  std::map<int, int> index;
  for (size_t i = 0; i < layout.positioners.size(); ++i) {
    LayoutEntry& e = layout.positioners[i];
    if (!index.emplace(e.id, static_cast<int>(i)).second)
      throw InputError(layout.origin, e.line, "duplicate id " + std::to_string(e.id));
    const Arm arm = layout_arm(model, e, layout.origin);
    if (e.obstacle_radius) {
      e.enabled = false;
      e.start.reset();  // it has no joints to pose: it rests at the model's datum
    }
    JointPose start = e.start.value_or(JointPose{model.alpha.datum, model.beta.datum});
    const double tol = 1e-9;
    const bool out_of_range = start.alpha < arm.alpha.min - tol ||
                              start.alpha > arm.alpha.max + tol ||
                              start.beta < arm.beta.min - tol || start.beta > arm.beta.max + tol;
    if (out_of_range || (!arm.fixed() && in_keep_out(arm, start))) {
      const std::string message =
          "positioner " + std::to_string(e.id) + ": start pose (" +
          fixed(start.alpha / kRadPerDeg, 3) + ", " + fixed(start.beta / kRadPerDeg, 3) + ") deg " +
          (out_of_range ? "is outside the joint ranges of model '" + model.name + "'"
                        : std::string("is inside its keep-out (keep_out_* columns)"));
      if (!skip_invalid) throw InputError(layout.origin, e.line, message, ExitCode::kInvalidScene);
      // It cannot be commanded safely: it stays where it is, an obstacle for its neighbours.
      e.enabled = false;
      s.skipped.push_back({e.id, "positioner", "start pose outside the joint ranges (disabled)",
                           where(layout.origin, e.line)});
    }
    s.arms.push_back(arm);
    s.start.push_back(start);
  }
  s.target_of.assign(layout.positioners.size(), -1);
  TargetSet kept;
  kept.origin = targets.origin;
  auto reject = [&](const Target& t, const std::string& reason, const std::string& message,
                    ExitCode code) {
    if (!skip_invalid) throw InputError(targets.origin, t.line, message, code);
    s.skipped.push_back({t.id, "target", reason, where(targets.origin, t.line)});
  };
  for (const Target& t : targets.targets) {
    auto it = index.find(t.id);
    if (it == index.end()) {
      reject(t, "unknown id",
             "unknown id " + std::to_string(t.id) + ": not in the layout " + layout.origin,
             ExitCode::kBadInput);
      continue;
    }
    if (s.target_of[it->second] >= 0)
      throw InputError(targets.origin, t.line, "a second target for id " + std::to_string(t.id));
    const Arm& arm = s.arms[it->second];
    if (arm.fixed()) {
      reject(t, "its id is a fixed obstacle",
             "target for id " + std::to_string(t.id) +
                 ": a fixed obstacle of the layout, not a positioner",
             ExitCode::kInvalidScene);
      continue;
    }
    const double r = (t.position - arm.base).norm();
    const double lo = std::abs(arm.l2 - arm.l1), hi = arm.l1 + arm.l2;
    // A target within the positioning tolerance of the annulus is reachable (its nearest pose
    // puts the fiber within tolerance): MOONS's own test cases put targets on the edge.
    const double slack = std::min(model.positioning_tolerance_mm, kReachSlackMm);
    if (r < lo - slack || r > hi + slack) {
      const std::string miss = fixed(r < lo ? lo - r : r - hi, 3);
      reject(t, "outside the patrol annulus (misses by " + miss + " mm)",
             "target of positioner " + std::to_string(t.id) + " is " + fixed(r, 3) +
                 " mm from its base, outside the patrol annulus [" + fixed(lo, 3) + ", " +
                 fixed(hi, 3) + "] mm (misses by " + miss + " mm)",
             ExitCode::kInvalidScene);
      continue;
    }
    if (!layout.positioners[it->second].enabled && skip_invalid) {
      s.skipped.push_back(
          {t.id, "target", "its positioner is disabled", where(targets.origin, t.line)});
      continue;
    }
    s.target_of[it->second] = static_cast<int>(kept.targets.size());
    kept.targets.push_back(t);
  }
  // Targets closer than the minimum fiber separation: the fibers (or their holders) would touch.
  const std::vector<CloseTargets> close = close_targets(kept, model.min_fiber_separation_mm);
  if (!close.empty() && !skip_invalid)
    throw InputError(targets.origin, kept.targets[close.front().a].line,
                     describe_close_targets(kept, close, model.min_fiber_separation_mm),
                     ExitCode::kInvalidScene);
  if (!close.empty()) {
    // Drop one of each pair: the lower priority, then the later line; a pair whose other
    // target is already dropped needs nothing.
    std::vector<bool> drop(kept.targets.size(), false);
    for (const CloseTargets& c : close) {
      if (drop[c.a] || drop[c.b]) continue;
      const Target& a = kept.targets[c.a];
      const Target& b = kept.targets[c.b];
      const bool drop_a = a.priority < b.priority || (a.priority == b.priority && a.line > b.line);
      const size_t loser = drop_a ? c.a : c.b;
      const Target& other = drop_a ? b : a;
      drop[loser] = true;
      s.skipped.push_back({kept.targets[loser].id, "target",
                           "closer than the minimum fiber separation to the target of " +
                               std::to_string(other.id) + " (" + fixed(c.distance_mm, 3) + " mm)",
                           where(targets.origin, kept.targets[loser].line)});
    }
    TargetSet rest;
    rest.origin = kept.origin;
    for (size_t k = 0; k < kept.targets.size(); ++k)
      if (!drop[k]) rest.targets.push_back(kept.targets[k]);
    kept = std::move(rest);
    s.target_of.assign(layout.positioners.size(), -1);
    for (size_t k = 0; k < kept.targets.size(); ++k)
      s.target_of[index.at(kept.targets[k].id)] = static_cast<int>(k);
  }
  s.model = std::move(model);
  s.layout = std::move(layout);
  s.targets = std::move(kept);
  return s;
}

Layout read_any_layout(const std::string& path, const Model& model) {
  if (ends_with(path, ".cfg")) return read_moons_configuration(path, model);
  if (const size_t plus = path.find('+'); plus != std::string::npos) {
    if (is_pfs_fibermap(path.substr(0, plus))) {
      const std::vector<std::string> parts = split_joined_paths(path);
      return read_pfs_layout(parts[0], {parts.begin() + 1, parts.end()});
    }
    return read_desi_layout(path.substr(0, plus), path.substr(plus + 1));
  }
  if (is_pfs_fibermap(path)) return read_pfs_layout(path, {});
  if (ends_with(path, "positionerTable.csv")) return read_sdssv_layout(path);
  if (ends_with(path, "fp-metrology.csv")) return read_desi_layout(path, "");
  return read_layout(path);
}

std::vector<std::string> split_joined_paths(const std::string& joined) {
  std::vector<std::string> parts;
  for (size_t at = 0;;) {
    const size_t next = joined.find('+', at);
    parts.push_back(joined.substr(at, next == std::string::npos ? next : next - at));
    if (next == std::string::npos) return parts;
    at = next + 1;
  }
}

TargetSet read_any_targets(const std::string& path, const Layout& layout, const Model* model) {
  if (ends_with(path, ".csv")) return read_targets(path);
  if (ends_with(path, ".par")) return read_sdssv_targets(path, layout, model);
  return read_moons_targets(path, layout);
}

}  // namespace fibertwin
