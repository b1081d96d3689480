// The pairs of positioners whose envelopes can ever touch, fixed by the bases (design.md §4).
#pragma once

#include <utility>
#include <vector>

#include "models/kinematics.h"

namespace fibertwin {

/// All pairs (i < j) with |base_i - base_j| < reach_i + reach_j (Model::reach_mm of each arm's
/// alpha length; a fixed obstacle's reach is its radius), sorted, without pairs of two fixed
/// obstacles; O(N) with a grid.
std::vector<std::pair<int, int>> neighbour_pairs(const std::vector<Arm>& arms, const Model& model);

}  // namespace fibertwin
