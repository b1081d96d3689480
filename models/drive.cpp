#include "models/drive.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "models/error.h"
#include "models/model.h"

namespace fibertwin {

JointDrive joint_drive(const Model& model, int joint) {
  FIBERTWIN_DEMAND(model.drive && model.drive->kind == DriveRules::Kind::kSegments,
                   "joint_drive: the model has no segment rule set");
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

const DriveRules& segment_rules(const Model& model, const std::string& what) {
  if (!model.drive)
    throw InputError(what + ": the model '" + model.name +
                         "' has no drive rule set (a \"drive\" object, docs/formats.md)",
                     ExitCode::kUsage);
  // The other kinds take any plan that passes check as it is: export makes their form of it.
  if (model.drive->kind != DriveRules::Kind::kSegments) {
    const bool points = model.drive->kind == DriveRules::Kind::kPoints;
    throw InputError(what + ": the model '" + model.name + "' has the " +
                         (points ? "point-list" : "move-table") + " rule set '" +
                         model.drive->name +
                         "', which takes any plan that passes check as it is: write its " +
                         (points ? "point lists" : "move tables") + " with fibertwin export --traj",
                     ExitCode::kUsage);
  }
  return *model.drive;
}

}  // namespace fibertwin
