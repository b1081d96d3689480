// Compaction (docs/method.md, "Compaction"): the way back played forward has every positioner
// arrive at once, when the slowest one of the way back does, though most could arrive long
// before. Each positioner's move is started earlier by a shift of its own, as far as one common
// shift and its own start allow; two whose shifts differ are checked by the guard's rule at every
// step, and where they would meet one is shifted as the other is (an early mover later, a late
// one less early) within what each allows. The few that no shift fits are planned again, one at a
// time, by the timed search (timed_search.h) among the others as shifted.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include "planner/problem.h"
#include "scenes/trajectory.h"

namespace fibertwin {

/// Shortens `trajectory` to the first rung of a ladder (the move ending at the last sample within
/// 1.0, 1.1, 1.2, ... lower bounds) at which the shifts settle and every positioner planned again
/// finds a timed path from its start to its final pose within the shortened move, and climbs the
/// ladder again on the shortened move, up to params.compact_passes times. Every positioner ends
/// where it did. Returns the samples saved (0: unchanged).
long compact(const Problem& problem, Trajectory& trajectory);

}  // namespace fibertwin
