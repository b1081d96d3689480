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

/// Whether every movable positioner of `problem` is exactly at its goal in `pose`.
bool all_at_goal(const Problem& problem, const std::vector<JointPose>& pose);

/// `pose` appended to `trajectory` as its sample at time `t`.
void record_sample(Trajectory& trajectory, double t, const std::vector<JointPose>& pose);

/// The stop rules both descents share, after `step`: every movable positioner at its goal
/// ("converged") or none closer to its goal for `stall_steps` ("stalled"). Sets `d.all_home` and
/// the stop reason; true if the descent stops.
bool stops_after(Descent& d, const Problem& problem, const std::vector<JointPose>& pose, long step,
                 long last_progress, long stall_steps);

/// Steps `problem` from `from` (on the 1e-6 degree grid) for at most `max_steps` steps.
/// `progress` (optional) gets (time, positioners at their goal, positioners sent to one).
Descent descend(const Problem& problem, const std::vector<JointPose>& from, long max_steps,
                const ProgressFn& progress = {});

}  // namespace fibertwin
