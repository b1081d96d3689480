#include "planner/point_export.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "models/error.h"
#include "planner/check.h"

namespace fibertwin {

namespace {

// Halvings before a positioner's error drops to none: 0.1 deg halved 8 times is under 0.0004
// deg, where a chord and the plan's samples differ by less than the file's six decimals.
constexpr int kHalvings = 8;

}  // namespace

PointExport export_point_paths(const Scene& scene, const Trajectory& plan, int threads,
                               const std::string& origin) {
  FIBERTWIN_DEMAND(scene.model.drive && scene.model.drive->kind == DriveRules::Kind::kPoints,
                   "export_point_paths: the model has no point-list rule set");
  require_passes_check(scene, plan, threads, origin);
  std::map<int, size_t> index;
  for (size_t i = 0; i < scene.layout.positioners.size(); ++i)
    index[scene.layout.positioners[i].id] = i;
  const double rule = scene.model.drive->max_error;
  std::vector<double> error(plan.positioners, rule);
  std::vector<int> halvings(plan.positioners, 0);
  PointExport out;
  for (;;) {
    ++out.rounds;
    out.paths = point_paths(scene, plan, error);
    const CheckResult c =
        check_trajectory(scene, point_paths_trajectory(out.paths, scene, "the plan"), threads);
    std::set<size_t> involved;
    for (const CheckResult::Collision& x : c.collisions) {
      involved.insert(index.at(x.id_a));
      involved.insert(index.at(x.id_b));
    }
    for (const CheckResult::Violation& x : c.violations) involved.insert(index.at(x.id));
    if (involved.empty()) {
      out.min_clearance_mm =
          *std::min_element(c.min_clearance_mm.begin(), c.min_clearance_mm.end());
      break;
    }
    bool cut = false;
    for (size_t i : involved) {
      if (error[i] == 0 || scene.layout.positioners[i].obstacle_radius) continue;
      error[i] = ++halvings[i] > kHalvings ? 0 : 0.5 * error[i];
      cut = true;
    }
    // Every unit involved already follows its own samples: the simplification is not the cause.
    if (!cut)
      throw InternalError("export: point lists that follow the plan's samples fail check (" +
                          first_problem(c) + ")");
  }
  for (size_t i = 0; i < plan.positioners; ++i) out.tightened += error[i] < rule;
  for (const PointPaths::Unit& u : out.paths.units)
    for (const auto& joint : u.joint) out.points += joint.size();
  return out;
}

}  // namespace fibertwin
