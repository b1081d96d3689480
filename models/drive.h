// A positioner driver's rule set: what a move sent to the electronics may contain (issue 12).
// Three kinds: segments of constant speed, each moving a joint by a whole number of motor steps
// (MOONS's waveform); per joint a list of (angle, time) points with the joint linear between
// them (SDSS-V's trajectories, as jaeger sends them to the robots); or rows in which both joints
// start together, each at the firmware's one cruise speed or its creep, then pause (DESI's move
// tables).
#pragma once

#include <string>

namespace fibertwin {

struct Model;

/// The rules of one driver, as the model file states them (docs/formats.md, "drive").
struct DriveRules {
  enum class Kind { kSegments, kPoints, kMoveTable };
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
  // kMoveTable, in radians and seconds at the joint (the gear's output); the file states them
  // at the motor, as DESI's firmware counts.
  double gear_ratio = 0;    ///< motor turns per joint turn
  double cruise_step = 0;   ///< one cruise motor step
  double creep_step = 0;    ///< one creep motor step
  double cruise_speed = 0;  ///< rad/s
  double creep_speed = 0;   ///< rad/s
  double ramp = 0;          ///< spin-up, and again spin-down, each at half cruise speed on average
  double min_cruise = 0;    ///< a joint cruises only for moves longer than two ramps and this
  int max_rows = 0;         ///< rows per positioner's table, the automatic ones included
  int max_pause_ms = 0;     ///< of one row's pause
  double backlash = 0;      ///< the antibacklash row's backup, rad (0: no such row)
  int backlash_dir[2] = {0, 0};  ///< alpha, beta: the final approach's direction, +1 or -1
  bool final_creep = false;      ///< a last creep row corrects what the steps left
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
/// when the model has none, or has a rule set of another kind, which needs no driven plan.
const DriveRules& segment_rules(const Model& model, const std::string& what);

}  // namespace fibertwin
