// The finishing stage (docs/method.md, "Deadlocks"): the few positioners every descent leaves
// short are brought to their goals one search at a time, the rest holding. Each gets a path from
// a search in its own joint space (lattice.h) around its neighbours as they stand; one with no
// such path asks a neighbour to step to the nearest pose off that path and come back after.
// Positioners that cannot touch move at once, so the stage costs the longest of its moves, not
// their sum.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <vector>

#include "planner/problem.h"
#include "scenes/trajectory.h"

namespace fibertwin {

struct Finish {
  int brought = 0;  ///< positioners brought to their goals
  int stepped = 0;  ///< neighbours that stepped aside for one
  int folded = 0;   ///< of those, the ones that folded out of its way (fold_through.h)
  /// Those left short that no path reaches from where they stand, at the search's resolution,
  /// even with every neighbour that can move out of the way: fixed neighbours wall them in.
  std::vector<size_t> walled_in;
};

/// Brings the positioners sent to a target but not at `goal` at the end of `trajectory` to their
/// goals: each holds from where it stopped gaining, and its moves start as soon as it and its
/// neighbours have stopped, extending the trajectory to at most `max_steps` steps. Every step
/// keeps every pair's swept clearance above the guard clearance.
Finish finish(const Problem& problem, const std::vector<JointPose>& goal, Trajectory& trajectory,
              long max_steps);

}  // namespace fibertwin
