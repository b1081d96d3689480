// Motor waveforms (issue 12): a move as the positioner driver runs it — per joint, a whole
// number of motor steps in each segment of the driver's rule set (models/drive.h). Converted
// from and to trajectories, checked against the rule set, and written in the driver's form.
#pragma once

#include <string>
#include <vector>

#include "scenes/trajectory.h"

namespace fibertwin {

struct Waveform {
  std::string rules;  ///< the rule set's name ("moons-waveform")
  std::string model;  ///< the model's name
  double segment_s = 0;
  double steps_per_rev[2] = {0, 0};  ///< alpha, beta
  struct Unit {
    int id = 0;
    JointPose start;            ///< rad, where the steps count from
    std::vector<int> steps[2];  ///< alpha, beta: signed steps per segment
  };
  std::vector<Unit> units;  ///< in layout order

  size_t segments() const { return units.empty() ? 0 : units.front().steps[0].size(); }
};

/// A broken rule: which positioner (0: the whole waveform), joint and segment, and how.
struct WaveformViolation {
  int id = 0;
  int joint = 0;     ///< 0 alpha, 1 beta
  long segment = 0;  ///< 0-based
  double t_s = 0;    ///< the segment's start
  std::string rule;  ///< "min steps", "max speed", "step change", "reversal without a stop", ...
  double value = 0, limit = 0;
  const char* where = "segment";  ///< what `segment` counts: "segment", or "point" in point paths
  std::string message() const;
};

/// The trajectory's motion in motor steps. Every sample time must be a whole number of segments
/// and every pose on its joint's step grid from the start pose (what `plan --drive` writes);
/// what is not is listed in `violations` (rule "segment grid" or "step grid").
struct WaveformConversion {
  Waveform waveform;
  std::vector<WaveformViolation> violations;
};
WaveformConversion waveform_from_trajectory(const Scene& scene, const Trajectory& trajectory);

/// Every segment that breaks `model`'s drive rule set (or its speed limits), in order; a waveform
/// made for another rule set (name, segment, steps per turn) is one violation "rule set".
std::vector<WaveformViolation> waveform_violations(const Model& model, const Waveform& waveform);

/// The waveform replayed: a sample at the end of every segment, each joint at its start plus
/// the steps so far (constant speed within a segment, as the driver runs it). Every positioner
/// of `layout` must be in the waveform (InputError naming the file otherwise).
Trajectory waveform_trajectory(const Waveform& waveform, const Layout& layout,
                               const std::string& origin);

enum class WaveformFormat {
  kMoons,       ///< `moons-waveform`: JSON, one positioner per line (docs/formats.md)
  kStepsTable,  ///< `steps-table`: CSV `id,motor,t_s,steps`, one row per moving segment
};
/// Writes atomically; the units sorted by id.
void write_waveform(const std::string& path, const Waveform& waveform, WaveformFormat format);
/// Reads a `moons-waveform` file; InputError naming the file and field on anything malformed.
Waveform read_waveform(const std::string& path);

}  // namespace fibertwin
