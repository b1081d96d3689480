// Two legs played at once where that is safe: leg A moves some positioners while every other
// waits at its start, leg B moves the others while those of A wait where A leaves them. Played
// one after the other they are safe by construction; overlap() starts B as early as the pairs
// between the two sets stay clear, and never later than the end of A.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <vector>

#include "planner/problem.h"
#include "scenes/trajectory.h"

namespace fibertwin {

/// `in_a[i]` marks the positioners that move in `a` (only they do); the others move only in `b`,
/// whose first sample is `a`'s first and in which those of A stay at `a`'s last. Returns the two
/// joined with B delayed by the least multiple of `delay_step` samples for which every pair of a
/// positioner of A and one of B keeps the guard clearance (swept, as the guard checks it).
Trajectory overlap(const Problem& problem, const Trajectory& a, const std::vector<uint8_t>& in_a,
                   const Trajectory& b, double dt, long delay_step);

}  // namespace fibertwin
