// A positioner driver's rule set: what a move sent to the electronics may contain (issue 12).
// Two kinds: segments of constant speed, each moving a joint by a whole number of motor steps
// (MOONS's waveform), or per joint a list of (angle, time) points with the joint linear between
// them (SDSS-V's trajectories, as jaeger sends them to the robots).
#pragma once

#include <string>

namespace fibertwin {

struct Model;

/// The rules of one driver, as the model file states them (docs/formats.md, "drive").
struct DriveRules {
  enum class Kind { kSegments, kPoints };
  std::string name;  ///< "moons-waveform", "sdssv-trajectory", ...
  Kind kind = Kind::kSegments;
  /// kPoints: how far (joint angle, rad) a joint's point list may stray from the plan's samples.
  double max_error = 0;
  // kSegments:
  double segment_s = 0;            ///< the length of one segment
  int max_segments = 0;            ///< segments per waveform
  int min_steps = 0;               ///< steps of a moving segment, at least ...
  int max_steps = 0;               ///< ... and at most
  int max_step_change = 0;         ///< between consecutive segments, from and to rest included
  double alpha_steps_per_rev = 0;  ///< motor steps per turn of the joint
  double beta_steps_per_rev = 0;
};

/// One joint's rules in steps per segment, the driver's and the model's together: a segment
/// holds (0) or moves between `lo` and `hi` steps; consecutive segments differ by at most
/// `change` steps (the model's max_relative_speed_change, read relative to full speed, and the
/// driver's max_step_change); the direction changes only through a held segment.
struct JointDrive {
  double rad_per_step = 0;
  int lo = 0, hi = 0, change = 0;
};

/// `joint` 0 = alpha, 1 = beta. Requires model.drive of kind kSegments.
JointDrive joint_drive(const Model& model, int joint);

/// The model's segment rule set, for `what` (a command, in the message): a usage InputError
/// when the model has none, or has a point-list rule set, which needs no driven plan.
const DriveRules& segment_rules(const Model& model, const std::string& what);

}  // namespace fibertwin
