// One leg of a move: the DNF stepped from given poses until every positioner is at its goal, no
// positioner progresses for the stall time (or, with arrival_stall_s, no more arrive for that
// long), or a step budget runs out. plan() joins legs: the forward descent, and the descent from
// the targets back to the start that it then reverses.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <string>
#include <vector>

#include "planner/planner.h"

namespace fibertwin {

struct Descent {
  Trajectory trajectory;  ///< sample 0 = the poses it started from; trailing stills dropped
  std::vector<double> min_clearance_mm;  ///< per layer, over all samples (1e300: no pair)
  int guard_cuts = 0;
  int escapes = 0;
  int yields = 0;
  long steps = 0;
  bool all_home = false;  ///< every movable positioner ended exactly at its goal
  std::string stop_reason;
};

/// Steps `problem` from `from` (on the 1e-6 degree grid) for at most `max_steps` steps.
/// `progress` (optional) gets (time, positioners at their goal, positioners sent to one).
Descent descend(const Problem& problem, const std::vector<JointPose>& from, long max_steps,
                const ProgressFn& progress = {});

}  // namespace fibertwin
