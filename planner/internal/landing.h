// Which motions a joint under a drive rule set can still end exactly where it must (the drive's
// landing, planner/drive.h).
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <cstdint>
#include <vector>

#include "models/drive.h"

namespace fibertwin {

/// The next segment's steps at rule-set speed `v` (signed): the interval [lo, hi] of one
/// direction, `rest` when holding is allowed next (|v| <= change).
struct NextSteps {
  int lo = 0, hi = 0;            ///< same sign as the motion; lo > hi when empty
  int back_lo = 0, back_hi = 0;  ///< from rest only: the other direction
  bool rest = false;
};
NextSteps next_steps(const JointDrive& d, int v);

/// The next segment when braking as hard as the rules allow (0 once within one change of rest).
int brake_step(const JointDrive& d, int v);
/// The steps the joint still moves while braking from `v` (signed, v itself not counted).
long brake_distance(const JointDrive& d, int v);

/// can_land(v, d): from speed v >= 0 towards the goal (0: at rest), the joint can move exactly
/// d >= 0 more steps, never backwards, and be at rest. Exact up to `cap` steps; beyond it every
/// distance can (the constructor proves the table's last stretch is all true).
class LandingTable {
 public:
  explicit LandingTable(const JointDrive& d);
  bool can_land(int v, long d) const;
  long cap() const { return cap_; }

 private:
  long cap_ = 0;
  int hi_ = 0;
  std::vector<uint8_t> ok_;  ///< [v * (cap + 1) + d]
};

}  // namespace fibertwin
