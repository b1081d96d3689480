// A plan as the point lists of the model's point-list rule set (SDSS-V's trajectories): few
// points per joint, within the rule set's angle error of the plan, and proved collision free.
#pragma once

#include <string>

#include "scenes/point_paths.h"

namespace fibertwin {

struct PointExport {
  PointPaths paths;
  int tightened = 0;            ///< positioners whose error had to be cut below the rule set's
  int rounds = 0;               ///< simplify-and-check rounds
  size_t points = 0;            ///< in all lists
  double min_clearance_mm = 0;  ///< of the lists' move, swept, over every layer
};

/// Each joint's samples simplified within the rule set's max error; where the simplified move
/// fails `check_trajectory` (a chord that cuts a corner past a neighbour, or into a keep-out),
/// the positioners involved are simplified again with half the error, and at last with none:
/// then their lists are the plan's own samples, so a plan that passes check always ends in
/// lists that do. InputError (exit code kCollision) naming `origin` (the plan's file) when the
/// plan itself fails check.
PointExport export_point_paths(const Scene& scene, const Trajectory& plan, int threads,
                               const std::string& origin);

}  // namespace fibertwin
