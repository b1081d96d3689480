#include "models/drive.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "models/error.h"
#include "models/model.h"

namespace fibertwin {

JointDrive joint_drive(const Model& model, int joint) {
  FIBERTWIN_DEMAND(model.drive.has_value(), "joint_drive: the model has no drive rule set");
  const DriveRules& d = *model.drive;
  const JointLimits& limits = joint == 0 ? model.alpha : model.beta;
  JointDrive j;
  j.rad_per_step =
      2 * std::numbers::pi / (joint == 0 ? d.alpha_steps_per_rev : d.beta_steps_per_rev);
  // Steps per segment at a speed; the slack keeps a speed that is exactly a whole number of
  // steps (250 steps at full speed) from rounding away.
  const auto steps = [&](double speed) { return speed * d.segment_s / j.rad_per_step; };
  j.lo = std::max(d.min_steps, static_cast<int>(std::ceil(steps(limits.min_speed) - 1e-9)));
  j.hi = std::min(d.max_steps, static_cast<int>(std::floor(steps(limits.max_speed) + 1e-9)));
  j.change = d.max_step_change;
  if (model.max_relative_speed_change > 0)
    j.change =
        std::min(j.change, static_cast<int>(std::floor(
                               model.max_relative_speed_change * steps(limits.max_speed) + 1e-9)));
  return j;
}

}  // namespace fibertwin
