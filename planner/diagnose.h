// Why a positioner is left short at the end of a plan, and who holds it: the wait-for graph over
// neighbour pairs at the final poses (issue 10). Written into the report per deadlocked positioner
// and shown by the HTML report.
#pragma once

#include <string>
#include <vector>

#include "planner/problem.h"
#include "scenes/trajectory.h"

namespace fibertwin {

struct Deadlock {
  size_t index = 0;           ///< the positioner, layout index
  std::string kind;           ///< see diagnose_deadlocks
  std::vector<int> blockers;  ///< ids of the neighbours in its way, closest first
  double since_s = 0;         ///< when it last came closer to its goal
};

/// For every positioner sent to a target and not on it at the end of `trajectory`, a kind:
/// "out of time" (still coming closer when the move ended), "target occupied" (its target pose
/// overlaps where a neighbour ended), "head-on pair" (it and a blocker that is also short wait for
/// each other), "cycle" (three or more short positioners wait in a ring), "chain" (it waits for a
/// short positioner that waits for another), "converged neighbour in the way", "obstacle" (a
/// disabled, held or infeasible neighbour), or "zones" (no neighbour within a millimetre of its
/// way: the repulsion holds it). `goals` are the goal poses the plan used (its parities). plan()
/// adds "walled in" where its finishing searches found no path at all (blockers: the fixed
/// neighbours within reach).
std::vector<Deadlock> diagnose_deadlocks(const Problem& problem, const Trajectory& trajectory,
                                         const std::vector<JointPose>& goals);

}  // namespace fibertwin
