// A search in the joint space of two positioners at once, every other one fixed: where one stands
// in the way of the other and no place it could step aside to lets it come back once the other
// has arrived, the two must pass each other moving together (docs/method.md, "Two at once").
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <optional>
#include <utility>
#include <vector>

#include "planner/internal/lattice.h"
#include "planner/problem.h"

namespace fibertwin {

/// pair_path's weight of its estimate by default: it runs towards the goals instead of filling
/// the product space (on the guarded MOONS field plain A* expanded 1.5-10 times as many pairs of
/// cells; the paths, once shortcut, were no shorter).
inline constexpr long kPairGreed = 10;

/// Paths for `a` from its pose in `poses` to `goal_a` and for `b` from its pose to `goal_b`
/// (each exactly), of equal length, sample by sample, within the speed limits and hard stops.
/// The search (best-first on the product of the two lattices, `spent` receiving the pairs of
/// cells it expanded; none within `max_nodes`) moves one of the two at a time, the other holding,
/// each move swept clear of the other and of every other positioner held at `poses` by the guard
/// clearance; its waypoints are then joined by straight moves of both at once wherever every step
/// of those keeps the guard's rule. `greed` weights the estimate of what is left against what is
/// spent: the greedier search runs deeper towards the goals, to longer paths.
std::optional<std::pair<StepPath, StepPath>> pair_path(const Problem& problem, size_t a, size_t b,
                                                       const std::vector<JointPose>& poses,
                                                       const JointPose& goal_a,
                                                       const JointPose& goal_b, long max_nodes,
                                                       long* spent = nullptr,
                                                       long greed = kPairGreed);

}  // namespace fibertwin
