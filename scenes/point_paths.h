// Point paths (issue 12): a move as per-joint lists of (angle, time) points, the joint linear
// between them and holding after the last — SDSS-V's trajectories, as kaiju's getPathPair gives
// them and jaeger sends them to the robots (per robot, "alpha" and "beta" lists of [degrees,
// seconds]). Made from a trajectory by keeping few of its samples, replayed exactly, checked
// against the model's ranges and speeds, written and read.
#pragma once

#include <string>
#include <vector>

#include "scenes/trajectory.h"
#include "scenes/waveform.h"

namespace fibertwin {

struct PointPaths {
  std::string rules;     ///< the rule set's name ("sdssv-trajectory")
  std::string model;     ///< the model's name
  double max_error = 0;  ///< rad: the rule set's, as written in the file
  struct Point {
    double angle = 0;  ///< rad
    double t_s = 0;
  };
  struct Unit {
    int id = 0;
    std::vector<Point> joint[2];  ///< alpha, beta: the first at t = 0, times increasing
  };
  std::vector<Unit> units;  ///< in layout order
};

/// The samples of one joint to keep so that the joint, linear between them, is within
/// `max_error` (rad) of every sample: first and last always (Ramer-Douglas-Peucker on the
/// samples, the error measured in angle at each sample's time). Indices, increasing.
std::vector<size_t> simplified_samples(const std::vector<double>& times,
                                       const std::vector<double>& angles, double max_error);

/// Every positioner's joints simplified, positioner i within `max_error[i]` (rad); fixed
/// obstacles have no lists.
PointPaths point_paths(const Scene& scene, const Trajectory& trajectory,
                       const std::vector<double>& max_error);

/// The move replayed, sampled at every time at which any list has a point: each joint is linear
/// between its points, so the trajectory's linear interpolation is the same motion, exactly.
/// Every positioner of the scene's layout must be in `paths` (InputError naming `origin`
/// otherwise); fixed obstacles hold their start poses.
Trajectory point_paths_trajectory(const PointPaths& paths, const Scene& scene,
                                  const std::string& origin);

/// Every point that breaks the lists' rules — the first at t = 0, times increasing, within the
/// unit's joint range, no faster than its speed limit from the point before — lists made for
/// another rule set or model (rule "rule set"), and units the scene does not have or lacks.
/// A violation's `segment` is the point's index.
std::vector<WaveformViolation> point_path_violations(const Scene& scene, const PointPaths& paths);

/// Writes atomically, the units sorted by id, one per line; angles in degrees.
void write_point_paths(const std::string& path, const PointPaths& paths);
/// InputError naming the file, line and field on anything malformed.
PointPaths read_point_paths(const std::string& path);
/// Is `path` a point-path file (its "format" field), not a waveform? False for anything else.
bool is_point_paths_file(const std::string& path);

}  // namespace fibertwin
