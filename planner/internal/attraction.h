// The attraction towards a goal in time-normalised joint coordinates (multiples of full speed),
// shared by the planner's step and the make-way look-ahead.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <algorithm>
#include <cmath>

namespace fibertwin {

/// (ua, ub): the move to the goal in units of one step at full speed, turned into the velocity:
/// the straight line at full speed on the slower axis (or landing within one step); with
/// `beta_first`, beta at full speed from the start and alpha only once it needs as long as beta
/// to finish, then at full speed: the same time as the straight line, the arm folded soonest.
inline void attraction(double& ua, double& ub, bool beta_first) {
  if (beta_first) {
    if (std::abs(ua) + 1 < std::abs(ub)) ua = 0;
    ua = std::clamp(ua, -1.0, 1.0);
    ub = std::clamp(ub, -1.0, 1.0);
  } else if (const double m = std::max(std::abs(ua), std::abs(ub)); m > 1) {
    ua /= m, ub /= m;
  }
}

}  // namespace fibertwin
