#include "scenes/sdssv.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "models/error.h"
#include "models/input_file.h"
#include "models/units.h"
#include "scenes/internal/csv.h"
#include "scenes/yanny.h"

namespace fibertwin {

namespace {

struct Hole {
  Vec2 xy, i, j;
  long line = 0;
};

// The SDSS tables are pandas dumps whose first header cell (the index) is empty: name it.
csv::Table read_pandas_csv(const std::string& path) {
  std::string s = read_input_file(path);
  if (!s.empty() && s[0] == ',') s.insert(0, "_pandas_index");
  return csv::Table::parse(s, path);
}

std::map<std::string, Hole> read_wok(const std::string& path) {
  const csv::Table t = read_pandas_csv(path);
  const int c_hole = t.column("holeID", true), c_x = t.column("xWok", true),
            c_y = t.column("yWok", true);
  const int c_ix = t.column("ix", true), c_iy = t.column("iy", true);
  const int c_jx = t.column("jx", true), c_jy = t.column("jy", true);
  std::map<std::string, Hole> holes;
  for (const csv::Row& row : t.rows()) {
    Hole h{Vec2(t.number(row, c_x), t.number(row, c_y)),
           Vec2(t.number(row, c_ix), t.number(row, c_iy)),
           Vec2(t.number(row, c_jx), t.number(row, c_jy)), row.line};
    if (h.i.norm() < 0.5 || h.j.norm() < 0.5)
      throw InputError(path, row.line,
                       "hole " + t.text(row, c_hole) + ": the unit vectors i, j are not unit");
    if (!holes.emplace(t.text(row, c_hole), h).second)
      throw InputError(path, row.line, "duplicate holeID '" + t.text(row, c_hole) + "'");
  }
  return holes;
}
}  // namespace

Layout read_sdssv_layout(const std::string& positioner_table) {
  const std::filesystem::path dir = std::filesystem::path(positioner_table).parent_path();
  const std::string wok_path = (dir / "wokCoords.csv").string();
  const csv::Table t = read_pandas_csv(positioner_table);
  if (!std::filesystem::exists(wok_path))
    throw InputError(positioner_table, 0,
                     "wokCoords.csv is missing beside it (the holes are joined on holeID)");
  const std::map<std::string, Hole> holes = read_wok(wok_path);
  const int c_hole = t.column("holeID", true), c_id = t.column("positionerID", true);
  const int c_len = t.column("alphaArmLen", true), c_ao = t.column("alphaOffset", true);
  const int c_bo = t.column("betaOffset", true), c_dx = t.column("dx", true),
            c_dy = t.column("dy", true);
  Layout layout;
  layout.origin = positioner_table;
  std::map<long, long> seen;
  for (const csv::Row& row : t.rows()) {
    auto hole = holes.find(t.text(row, c_hole));
    if (hole == holes.end())
      throw InputError(positioner_table, row.line,
                       "holeID '" + t.text(row, c_hole) + "' is not in " + wok_path);
    LayoutEntry e;
    e.line = row.line;
    const long id = t.integer(row, c_id);
    if (id < 0 || id >= kSdssvFiducialId)
      throw InputError(positioner_table, row.line,
                       "positionerID " + std::to_string(id) + " is out of range");
    if (auto [it, fresh] = seen.emplace(id, row.line); !fresh)
      throw InputError(positioner_table, row.line,
                       "duplicate positionerID " + std::to_string(id) + " (first on line " +
                           std::to_string(it->second) + ")");
    e.id = static_cast<int>(id);
    const Hole& h = hole->second;
    e.base = h.xy + t.number(row, c_dx) * h.i + t.number(row, c_dy) * h.j;
    e.orient = std::atan2(h.i.y(), h.i.x()) + t.number(row, c_ao) * kRadPerDeg;
    const double beta_offset = t.number(row, c_bo) * kRadPerDeg;
    e.arm.alpha_length = t.number(row, c_len);
    e.arm.beta_min = beta_offset;
    e.arm.beta_max = std::numbers::pi + beta_offset;
    e.start = JointPose{0.0, std::numbers::pi + beta_offset};
    layout.positioners.push_back(e);
  }
  if (layout.positioners.empty()) throw InputError(positioner_table, 0, "no robots");
  // Fiducials: fixed obstacles, discs of kaiju's fiducial collision buffer (docs/formats.md).
  const std::string fid_path = (dir / "fiducialCoords.csv").string();
  if (std::filesystem::exists(fid_path)) {
    const csv::Table f = read_pandas_csv(fid_path);
    const int c_x = f.column("xWok", true), c_y = f.column("yWok", true);
    int k = 0;
    for (const csv::Row& row : f.rows()) {
      LayoutEntry e;
      e.line = row.line;
      e.id = kSdssvFiducialId + k++;
      e.base = Vec2(f.number(row, c_x), f.number(row, c_y));
      e.enabled = false;
      e.obstacle_radius = kSdssvFiducialRadiusMm;
      layout.positioners.push_back(e);
    }
  }
  return layout;
}

namespace {

TargetSet conf_summary_targets(const YannyFile& y, const Layout& layout, const Model* model) {
  const YannyTable& fm = y.table("FIBERMAP");
  const int c_id = fm.member(y.origin, "positionerId"), c_type = fm.member(y.origin, "fiberType");
  const int c_as = fm.member(y.origin, "assigned"), c_a = fm.member(y.origin, "alpha");
  const int c_b = fm.member(y.origin, "beta");
  std::map<int, size_t> index;
  for (size_t i = 0; i < layout.positioners.size(); ++i) index[layout.positioners[i].id] = i;
  TargetSet set;
  set.origin = y.origin;
  std::map<int, long> seen;
  for (const YannyRow& row : fm.rows) {
    const std::string& type = row.cells[c_type];
    if ((type != "BOSS" && type != "APOGEE") || row.cells[c_as] != "1") continue;
    const int id = static_cast<int>(y.number(fm, row, c_id));
    auto it = index.find(id);
    // A robot replaced since the configuration (its id is not in this calibration) keeps no target.
    if (it == index.end()) continue;
    if (auto [first, fresh] = seen.emplace(id, row.line); !fresh)
      throw InputError(y.origin, row.line,
                       "a second assigned fibre for positioner " + std::to_string(id) +
                           " (first on line " + std::to_string(first->second) + ")");
    // Where fibertwin's fibre is at the configuration's pose (SDSS angles plus the offsets).
    const LayoutEntry& e = layout.positioners[it->second];
    Arm arm;
    arm.base = e.base;
    arm.orient = e.orient;
    arm.l1 = e.arm.alpha_length.value_or(model ? model->alpha_length_mm : 7.4);
    arm.l2 = e.arm.beta_length.value_or(model ? model->beta_length_mm : 15.0);
    const double beta_offset = e.arm.beta_min.value_or(0.0);
    const JointPose pose{y.number(fm, row, c_a) * kRadPerDeg,
                         y.number(fm, row, c_b) * kRadPerDeg + beta_offset};
    Target t;
    t.id = id;
    t.line = row.line;
    t.position = fiber_position(arm, pose);
    // fibertwin's on-axis fibre can come closer to a neighbour's than the real off-axis ones:
    // keep the model's minimum separation by dropping the later target of such a pair.
    bool clear = true;
    for (const Target& other : set.targets)
      clear = clear &&
              (!model || (other.position - t.position).norm() >= model->min_fiber_separation_mm);
    if (!clear) continue;
    t.parity = parity_of(pose.beta);
    set.targets.push_back(t);
  }
  if (set.targets.empty())
    throw InputError(y.origin, fm.line, "no assigned BOSS or APOGEE fibre in FIBERMAP");
  return set;
}

TargetSet plug_plate_targets(const YannyFile& y, const Layout& layout, const Model* model) {
  if (!model)
    throw InputError(y.origin, 0, "a plug plate is mapped onto robots: a model is needed");
  const YannyTable& pm = y.table("PLUGMAPOBJ");
  const int c_type = pm.member(y.origin, "holeType"), c_x = pm.member(y.origin, "xFocal");
  const int c_y = pm.member(y.origin, "yFocal");
  std::vector<Arm> arms;
  // Each robot as make_scene mounts it; a fiducial is a disc that reaches nothing.
  for (const LayoutEntry& e : layout.positioners)
    arms.push_back(layout_arm(*model, e, layout.origin));
  TargetSet set;
  set.origin = y.origin;
  std::vector<bool> taken(arms.size(), false);
  const double sep = model->min_fiber_separation_mm;
  for (const YannyRow& row : pm.rows) {
    if (row.cells[c_type] != "OBJECT") continue;
    const Vec2 p(y.number(pm, row, c_x), y.number(pm, row, c_y));
    bool clear = true;
    for (const Target& t : set.targets) clear = clear && (t.position - p).norm() >= sep;
    if (!clear) continue;
    // Greedy: the nearest free enabled robot that reaches the hole within its hard stops.
    int best = -1;
    double best_d = 1e300;
    for (size_t i = 0; i < arms.size(); ++i) {
      if (taken[i] || !layout.positioners[i].enabled) continue;
      const double d = (arms[i].base - p).norm();
      if (d >= best_d || !reachable(arms[i], p, -1e-6)) continue;
      if (!inverse_kinematics(arms[i], p, Parity::kR, 0.0) &&
          !inverse_kinematics(arms[i], p, Parity::kL, 0.0))
        continue;
      best = static_cast<int>(i), best_d = d;
    }
    if (best < 0) continue;
    taken[best] = true;
    Target t;
    t.id = layout.positioners[best].id;
    t.line = row.line;
    t.position = p;
    set.targets.push_back(t);
  }
  if (set.targets.empty())
    throw InputError(y.origin, pm.line, "no OBJECT hole lies in any robot's patrol disk");
  return set;
}

}  // namespace

TargetSet read_sdssv_targets(const std::string& path, const Layout& layout, const Model* model) {
  const YannyFile y = read_yanny(path);
  if (y.tables.count("FIBERMAP")) return conf_summary_targets(y, layout, model);
  if (y.tables.count("PLUGMAPOBJ")) return plug_plate_targets(y, layout, model);
  throw InputError(
      path, 0,
      "neither FIBERMAP (a confSummary) nor PLUGMAPOBJ (a plug plate): not an SDSS-V target file");
}

}  // namespace fibertwin
