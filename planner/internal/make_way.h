// Making way (a temporary sub-goal, paper Fig. 4): when a positioner is stuck and has no escape
// left, the neighbour that comes closest to it steps aside — its alpha turned, or its arm folded —
// to the pose, among a few, that leaves the stuck one the most room, sits there for a while and
// then heads for its own goal again.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <optional>
#include <vector>

#include "planner/problem.h"

namespace fibertwin {

/// Where `stuck` would be after `horizon_s` more on its way to `heading` (as the attraction
/// moves it, beta first where the problem says so), within its hard stops.
JointPose pose_ahead(const Problem& problem, size_t stuck, const JointPose& now,
                     const JointPose& heading, double horizon_s);

/// The neighbour to ask: the one in the way (the closest to `stuck` at `ahead`, every other
/// positioner at `poses`, if closer than a millimetre) if `may_yield` allows it, else the
/// closest to `stuck` now that may yield; -1 if none may.
int blocker_ahead(const Problem& problem, size_t stuck, const JointPose& ahead,
                  const std::vector<JointPose>& poses, const std::vector<uint8_t>& may_yield);

/// Where `blocker` should step to make way for `stuck` heading to `stuck_heading`: a pose within
/// its hard stops, clear of its other neighbours at `poses` by the guard clearance, with more room
/// for `stuck` than it leaves now; none if no candidate does better.
std::optional<JointPose> make_way_pose(const Problem& problem, size_t blocker, size_t stuck,
                                       const JointPose& stuck_heading,
                                       const std::vector<JointPose>& poses);

}  // namespace fibertwin
