// Making way (a temporary sub-goal, paper Fig. 4): when a positioner is stuck and has no escape
// left, the neighbour that comes closest to it steps aside — its alpha turned, or its arm folded —
// to the pose, among a few, that leaves the stuck one the most room, sits there for a while and
// then heads for its own goal again.
#pragma once

#include <optional>
#include <vector>

#include "planner/problem.h"

namespace fibertwin {

/// The neighbour of `stuck` (index) that comes closest to it at `poses`, among those `may_yield`
/// allows; -1 if none. `clearance` is [pair * layers + layer] at `poses`.
int nearest_blocker(const Problem& problem, size_t stuck, const std::vector<double>& clearance,
                    const std::vector<uint8_t>& may_yield);

/// Where `blocker` should step to make way for `stuck` heading to `stuck_heading`: a pose within
/// its hard stops, clear of its other neighbours at `poses` by the guard clearance, with more room
/// for `stuck` than it leaves now; none if no candidate does better.
std::optional<JointPose> make_way_pose(const Problem& problem, size_t blocker, size_t stuck,
                                       const JointPose& stuck_heading,
                                       const std::vector<JointPose>& poses);

}  // namespace fibertwin
