// One joint's step on the 1e-6 degree grid within its speed limit and hard stops.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <cmath>

#include "models/model.h"
#include "models/units.h"

namespace fibertwin {

/// `from` (on the grid) moved by `step` (|step| <= the speed limit), rounded to the grid (so that
/// a goal on the grid is reached exactly) but never past the speed limit or the hard stops.
inline double step_on_grid(double from, double step, const JointLimits& limits, double dt) {
  double units = std::round(step / kAngleGridRad);
  double next = quantize_angle(from + units * kAngleGridRad);
  if (std::abs(next - from) > limits.max_speed * dt) {
    units -= units > 0 ? 1 : -1;
    next = quantize_angle(from + units * kAngleGridRad);
  }
  if (next > limits.max) next = quantize_angle(limits.max - 0.5 * kAngleGridRad);
  if (next < limits.min) next = quantize_angle(limits.min + 0.5 * kAngleGridRad);
  if (next > limits.max || next < limits.min || std::abs(next - from) > limits.max_speed * dt)
    next = from;
  return next;
}

}  // namespace fibertwin
