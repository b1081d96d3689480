// What the renderer shows of a move at one instant: each positioner's pose (linearly
// interpolated between trajectory samples, as the checkers assume) and its state. Reads the
// trajectory, never changes it.
#pragma once

#include <string>
#include <vector>

#include "scenes/scene.h"
#include "scenes/trajectory.h"

namespace fibertwin::render {

/// A positioner's state, which picks its colour.
enum class Status {
  kIdle,        ///< no target, not moving
  kMoving,      ///< pose changes in the current sample interval (never at the final sample)
  kConverged,   ///< fiber within the model's positioning tolerance of its target
  kStalled,     ///< has a target, not converged, not moving, before the end of the move
  kDeadlocked,  ///< the same at the final sample
  kContact,     ///< in contact at this instant, as reported by the twin
};

/// A contact reported by the twin: the positioner ids touching from first_s to last_s (an
/// instant when both are equal).
struct Contact {
  double first_s = 0, last_s = 0;
  std::vector<int> ids;
  double deepest_s = -1;  ///< the twin's deepest instant (`t_s` beside `first_s`), or -1
  std::string layer;      ///< the twin's layer name, when given
};

/// Reads the `contacts` array of a twin report JSON. Tolerant: takes the interval from
/// `first_s`/`last_s` (the twin's contact episodes) or the instant from `t_s` (or `t`,
/// `time_s`), the ids from `ids` (or `id_a`/`id_b`), and skips entries without a time or ids.
/// Throws InputError only when the file cannot be read or is not JSON.
std::vector<Contact> read_contacts(const std::string& path);

/// Poses and states of every positioner at one instant.
struct Snapshot {
  double t_s = 0;
  std::vector<JointPose> poses;  ///< index-aligned with the layout
  std::vector<Status> status;
  int converged = 0;  ///< positioners with a target that are converged
  int moving = 0;
  int targets = 0;
};

/// The instants to draw: every sample when `fps` <= 0, else 0, 1/fps, ... up to and including
/// the final sample time.
std::vector<double> frame_times(const Trajectory& trajectory, double fps);

/// The snapshot at time `t_s` (clamped to the trajectory). Contacts whose interval comes within
/// `contact_window_s` of t_s mark their positioners as in contact.
Snapshot snapshot_at(const Scene& scene, const Trajectory& trajectory, double t_s,
                     const std::vector<Contact>& contacts = {}, double contact_window_s = 0);

}  // namespace fibertwin::render
