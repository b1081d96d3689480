// Compaction (docs/method.md, "Compaction"): the way back played forward has every positioner
// arrive at once, when the slowest one of the way back does, though most could arrive long
// before. Every positioner that starts moving late is moved earlier by one common shift, so the
// timing between any two of them, and with it every check of the guard between them, is
// unchanged; the few that move before the shift keep their moves with a wait shortened where that
// fits, else are planned again, one at a time, by the timed search (timed_search.h) among the
// others as shifted.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include "planner/problem.h"
#include "scenes/trajectory.h"

namespace fibertwin {

/// Shortens `trajectory` by the largest shift of a ladder (the move ending at 1.0, 1.1, 1.2, ...
/// lower bounds) for which every positioner that moves before it finds a timed path from its
/// start to its final pose within the shortened move. Every positioner ends where it did.
/// Returns the samples saved (0: unchanged).
long compact(const Problem& problem, Trajectory& trajectory);

}  // namespace fibertwin
