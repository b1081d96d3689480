// The pairs of positioners whose envelopes can ever touch, fixed by the bases (design.md §4).
#pragma once

#include <utility>
#include <vector>

#include "models/kinematics.h"

namespace fibertwin {

/// Largest distance from its base that any envelope capsule of `arm` can reach.
double arm_reach(const Arm& arm, const Model& model);

/// All pairs (i < j) with |base_i - base_j| < reach_i + reach_j, sorted; O(N) with a grid.
std::vector<std::pair<int, int>> neighbour_pairs(const std::vector<Arm>& arms, const Model& model);

}  // namespace fibertwin
