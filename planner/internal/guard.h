// The step-safety guard: makes collision freedom a property of the planner (design.md §4).
#pragma once

#include <vector>

#include "planner/problem.h"

namespace fibertwin {

/// Given the safe current poses and each positioner's proposed next pose, shortens (to half) and
/// then holds moves until every neighbour pair's linearly interpolated motion keeps its reference
/// envelope clearance at or above the guard clearance (with params.async_guard: for any timing of
/// the two moves, swept_apart). Holding everyone is safe, so this always
/// ends. `next` is overwritten with the accepted poses; returns the number of moves cut.
/// `clearance` holds [pair * layers + layer] at the current poses and is updated to `next`.
int guard_step(const Problem& problem, const std::vector<JointPose>& current,
               std::vector<JointPose>& next, std::vector<double>& clearance);

/// The smallest reference-envelope clearance, over the layers, of positioners i and j at the
/// given poses.
double pose_clearance(const Scene& scene, size_t i, const JointPose& pose_i, size_t j,
                      const JointPose& pose_j);

/// The reference-envelope clearance of every pair and layer at `poses`.
void pair_clearances(const Problem& problem, const std::vector<JointPose>& poses,
                     std::vector<double>& clearance);

}  // namespace fibertwin
