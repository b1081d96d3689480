// The way back (SDSS-V's idea, design.md §5): the move from the targets to the start is far
// easier to plan than the forward one when the start is the folded datum, in which no two
// positioners can touch; played backwards, it is a valid forward move (both guards are symmetric
// in time: a linear motion reversed is the same segment, a pair of swept volumes the same pair).
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <memory>
#include <vector>

#include "planner/problem.h"

namespace fibertwin {

/// A problem whose positioners start at `from` and head for `to` (the forward problem's start
/// poses, or where a first leg left them), in its own copy of the scene, with those `frozen`
/// marks never moving. Beta goes first (PlannerParams::beta_first) and stuck positioners'
/// neighbours make way (reverse_yields). Priorities and zones are the forward problem's; the pairs'
/// final configurations are those of the new goals.
struct Reversed {
  Scene scene;
  Problem problem;
};
std::unique_ptr<Reversed> reversed_problem(const Problem& forward,
                                           const std::vector<JointPose>& from,
                                           const std::vector<JointPose>& to,
                                           const std::vector<uint8_t>& frozen);

/// The problem with other goals (parities) for its positioners.
Problem with_goals(const Problem& forward, const std::vector<JointPose>& goals);

/// Leg 0: the positioners `moving` marks head from their starts for `goals` (where the way back
/// left them), every other one frozen at its start.
Problem approach_problem(const Problem& forward, const std::vector<uint8_t>& moving,
                         const std::vector<JointPose>& goals);

/// The forward problem with only the positioners `sent` marks moving to their targets; the others
/// never leave their start poses.
Problem restricted_problem(const Problem& forward, const std::vector<uint8_t>& sent);

/// The neighbour pairs (indices into problem.pairs) whose reference envelopes at `poses` come
/// closer than `threshold` on some layer.
std::vector<int> close_pairs(const Problem& problem, const std::vector<JointPose>& poses,
                             double threshold);

}  // namespace fibertwin
