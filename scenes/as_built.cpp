#include "scenes/as_built.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "models/error.h"
#include "models/random.h"
#include "models/units.h"
#include "scenes/internal/csv.h"

namespace fibertwin {

namespace {

// A unit built further from nominal than this is not one the planner's model describes: more
// likely a column in the wrong unit (micrometres, radians) than a real build.
constexpr double kMaxLengthMm = 1.0;
constexpr double kMaxAngleRad = 2.0 * kRadPerDeg;
// Normal draws are cut here: a tail without end would give, once in a long campaign, a unit no
// factory ships.
constexpr double kMaxSigmas = 4.0;

std::map<int, size_t> index_of_ids(const Scene& scene) {
  std::map<int, size_t> index;
  for (size_t i = 0; i < scene.layout.positioners.size(); ++i)
    index.emplace(scene.layout.positioners[i].id, i);
  return index;
}

// Throws unless `u` is within the bounds above; `where` and `line` name it in the message.
void check_unit(const UnitBuild& u, const std::string& origin, long line, int id) {
  const std::string who = "positioner " + std::to_string(id) + ": ";
  auto length = [&](double v, const char* what) {
    if (!(std::abs(v) <= kMaxLengthMm))
      throw InputError(origin, line,
                       who + what + " of " + std::to_string(v) +
                           " mm is beyond the 1 mm an as-built unit may differ (wrong unit?)");
  };
  auto angle = [&](double v, const char* what, bool play) {
    if (!(std::abs(v) <= kMaxAngleRad) || (play && v < 0))
      throw InputError(origin, line,
                       who + what + " of " + std::to_string(v * kDegPerRad) + " deg: expected " +
                           (play ? "[0, 2]" : "[-2, 2]") + " degrees");
  };
  length(u.base_offset.x(), "the base offset dx");
  length(u.base_offset.y(), "the base offset dy");
  length(u.alpha_length_delta_mm, "the alpha arm's length error");
  length(u.beta_length_delta_mm, "the beta arm's length error");
  angle(u.alpha_offset, "the alpha zero error", false);
  angle(u.beta_offset, "the beta zero error", false);
  angle(u.alpha_backlash, "the alpha backlash", true);
  angle(u.beta_backlash, "the beta backlash", true);
}

}  // namespace

UnitBuild& UnitBuild::operator+=(const UnitBuild& o) {
  base_offset += o.base_offset;
  alpha_length_delta_mm += o.alpha_length_delta_mm;
  beta_length_delta_mm += o.beta_length_delta_mm;
  alpha_offset += o.alpha_offset;
  beta_offset += o.beta_offset;
  alpha_backlash += o.alpha_backlash;
  beta_backlash += o.beta_backlash;
  return *this;
}

bool Build::nominal() const {
  return std::all_of(units.begin(), units.end(),
                     [](const UnitBuild& u) { return u == UnitBuild{}; });
}

Build nominal_build(const Scene& scene) {
  return Build{std::vector<UnitBuild>(scene.arms.size())};
}

Build read_build(const std::string& path, const Scene& scene) {
  const csv::Table t = csv::Table::read(path);
  const int c_id = t.column("id", true);
  struct Column {
    const char* name;
    double scale;
    double* (*field)(UnitBuild&);
  };
  const Column columns[] = {
      {"dx_mm", 1.0, [](UnitBuild& u) { return &u.base_offset.x(); }},
      {"dy_mm", 1.0, [](UnitBuild& u) { return &u.base_offset.y(); }},
      {"alpha_length_delta_mm", 1.0, [](UnitBuild& u) { return &u.alpha_length_delta_mm; }},
      {"beta_length_delta_mm", 1.0, [](UnitBuild& u) { return &u.beta_length_delta_mm; }},
      {"alpha_offset_deg", kRadPerDeg, [](UnitBuild& u) { return &u.alpha_offset; }},
      {"beta_offset_deg", kRadPerDeg, [](UnitBuild& u) { return &u.beta_offset; }},
      {"alpha_backlash_deg", kRadPerDeg, [](UnitBuild& u) { return &u.alpha_backlash; }},
      {"beta_backlash_deg", kRadPerDeg, [](UnitBuild& u) { return &u.beta_backlash; }}};
  std::vector<std::pair<int, const Column*>> present;
  for (const Column& c : columns)
    if (const int k = t.column(c.name, false); k >= 0) present.emplace_back(k, &c);
  if (present.empty())
    throw InputError(path, t.header_line(),
                     "no as-built column (expected any of dx_mm, dy_mm, alpha_length_delta_mm, "
                     "beta_length_delta_mm, alpha_offset_deg, beta_offset_deg, "
                     "alpha_backlash_deg, beta_backlash_deg)");
  const std::map<int, size_t> index = index_of_ids(scene);
  Build build = nominal_build(scene);
  std::map<long, long> seen;
  for (const csv::Row& row : t.rows()) {
    const long id = t.integer(row, c_id);
    if (auto [it, fresh] = seen.emplace(id, row.line); !fresh)
      throw InputError(path, row.line,
                       "column 'id': positioner " + std::to_string(id) + " again (first on line " +
                           std::to_string(it->second) + ")");
    const auto at = index.find(static_cast<int>(id));
    if (id < 0 || id > 100000000 || at == index.end())
      throw InputError(path, row.line,
                       "column 'id': no positioner " + std::to_string(id) + " in the layout " +
                           scene.layout.origin);
    if (scene.arms[at->second].fixed())
      throw InputError(path, row.line,
                       "column 'id': " + std::to_string(id) +
                           " is a fixed obstacle, not a positioner: it has no build");
    UnitBuild& u = build.units[at->second];
    for (const auto& [k, c] : present)
      if (!t.text(row, k).empty()) *c->field(u) = t.number(row, k) * c->scale;
    check_unit(u, path, row.line, static_cast<int>(id));
  }
  return build;
}

Build build_from_layout(const Layout& measured, const Scene& scene) {
  const std::map<int, size_t> index = index_of_ids(scene);
  Build build = nominal_build(scene);
  for (const LayoutEntry& e : measured.positioners) {
    const auto at = index.find(e.id);
    if (at == index.end())
      throw InputError(
          measured.origin, e.line,
          "no positioner " + std::to_string(e.id) + " in the layout " + scene.layout.origin);
    const Arm& planned = scene.arms[at->second];
    if (planned.fixed() || e.obstacle_radius) continue;  // an obstacle is where it is
    UnitBuild& u = build.units[at->second];
    u.base_offset = e.base - planned.base;
    u.alpha_length_delta_mm = e.arm.alpha_length.value_or(scene.model.alpha_length_mm) - planned.l1;
    u.beta_length_delta_mm = e.arm.beta_length.value_or(scene.model.beta_length_mm) - planned.l2;
    u.alpha_offset = std::remainder(e.orient - planned.orient, 2 * std::numbers::pi);
    check_unit(u, measured.origin, e.line, e.id);
  }
  return build;
}

Build sample_build(const Scene& scene, const Build& base, const BuildSpread& spread, uint64_t seed,
                   long trial) {
  Build out = base;
  for (size_t i = 0; i < scene.arms.size(); ++i) {
    if (scene.arms[i].fixed()) continue;
    const uint64_t id = static_cast<uint64_t>(scene.layout.positioners[i].id);
    // Draw b of unit `id` in `trial`: the same draw whatever the order of units or trials.
    auto normal = [&](uint64_t b, double sd) {
      if (sd == 0) return 0.0;
      return sd * std::clamp(gaussian_at(seed, trial, id, b), -kMaxSigmas, kMaxSigmas);
    };
    auto even = [&](uint64_t b, double max) { return max * uniform_at(seed, trial, id, 100 + b); };
    UnitBuild d;
    d.base_offset = Vec2(normal(0, spread.base_sd_mm), normal(1, spread.base_sd_mm));
    d.alpha_length_delta_mm = normal(2, spread.alpha_length_sd_mm);
    d.beta_length_delta_mm = normal(3, spread.beta_length_sd_mm);
    d.alpha_offset = normal(4, spread.alpha_offset_sd);
    d.beta_offset = normal(5, spread.beta_offset_sd);
    d.alpha_backlash = even(0, spread.alpha_backlash_max);
    d.beta_backlash = even(1, spread.beta_backlash_max);
    out.units[i] += d;
  }
  return out;
}

std::vector<Arm> built_arms(const Scene& scene, const Build& build) {
  FIBERTWIN_DEMAND(build.units.size() == scene.arms.size(), "as-built: one build per unit");
  std::vector<Arm> arms = scene.arms;
  for (size_t i = 0; i < arms.size(); ++i) {
    if (arms[i].fixed()) continue;
    const UnitBuild& u = build.units[i];
    arms[i].base += u.base_offset;
    arms[i].l1 += u.alpha_length_delta_mm;
    arms[i].l2 += u.beta_length_delta_mm;
  }
  return arms;
}

}  // namespace fibertwin
