// An elliptical avoidance zone (eq. (6)-(7)) as the problem holds it, one per layer; how zones
// are shaped and how a pair's weighted distance is computed is the planner's own business
// (planner/internal/zones.h).
#pragma once

namespace fibertwin {

/// One elliptical avoidance zone of eq. (6)-(7): centred at s along the beta arm.
struct Zone {
  double center_s_mm = 0;
  double semi_major_mm = 0;  ///< along the arm
  double semi_minor_mm = 0;
  double singular = 0;  ///< d: below this weighted distance the capsules must intersect
};

}  // namespace fibertwin
