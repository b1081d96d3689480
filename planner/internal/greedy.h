// The way back stepped as SDSS-V's planner kaiju steps it (its MDP path generation): the
// positioners one after another, in an order drawn afresh each step. Each goes straight for its
// goal (both joints a full step) where that is clear and no neighbour is near; else it takes the
// best of the nine moves (each joint back, held or on by a full step) drawn in a random order, up
// to the first that does not clear: hemmed in, a positioner wanders, which is what frees most
// deadlocks. Best is closest to its goal; one at its goal that a neighbour comes near makes way,
// now and then taking the move furthest from its neighbours instead. A move clears if it stays
// out of the unit's keep-out and keeps the guard's rule (guard.h pair_step_clear) against the
// moves its neighbours took before it in the step and the poses of those after it; every pair is so
// checked by whichever of the two moves second, and holding is always clear, so the descent is
// collision free by construction. The draws are a hash of the step and the positioner:
// deterministic. Sequential within a step, still O(N) per step.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <vector>

#include "planner/internal/descent.h"

namespace fibertwin {

/// Steps `problem` from `from` (on the grid, clear by the guard clearance) for at most
/// `max_steps` steps, or until every movable positioner is at its goal, or none has come closer
/// to its goal for `params.stall_time_s`. guard_cuts, escapes and yields stay 0.
Descent descend_greedy(const Problem& problem, const std::vector<JointPose>& from, long max_steps);

}  // namespace fibertwin
