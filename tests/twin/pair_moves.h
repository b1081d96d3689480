// Two-positioner scenes and linear moves, shared by the twin's tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "models/units.h"
#include "tests/testing/helpers.h"

namespace fibertwin::testing {

/// A two-positioner scene without targets (default MOONS), bases at `a` and `b`; start poses
/// come from the trajectories.
inline Scene pair_scene(Vec2 a, Vec2 b, Model model = load_model("moons")) {
  Layout layout;
  layout.origin = "test";
  layout.positioners.push_back(layout_entry(1, a, std::nullopt, true, 0, 1));
  layout.positioners.push_back(layout_entry(2, b, std::nullopt, true, 0, 2));
  return make_scene(std::move(model), layout, TargetSet{"test", {}}, "pair");
}

/// Joints move linearly from `from` to `to` in `duration` s, sampled every `dt`, then hold for
/// ten samples.
inline Trajectory linear_move(const std::vector<JointPose>& from, const std::vector<JointPose>& to,
                              double duration, double dt) {
  Trajectory tr;
  tr.positioners = from.size();
  const int samples = std::max(1, static_cast<int>(std::round(duration / dt)));
  for (int k = 0; k <= samples + 10; ++k) {
    const double f = std::min(1.0, static_cast<double>(k) / samples);
    tr.times.push_back(k * dt);
    for (size_t i = 0; i < from.size(); ++i) {
      tr.alpha.push_back(quantize_angle(from[i].alpha + f * (to[i].alpha - from[i].alpha)));
      tr.beta.push_back(quantize_angle(from[i].beta + f * (to[i].beta - from[i].beta)));
    }
  }
  return tr;
}

}  // namespace fibertwin::testing
