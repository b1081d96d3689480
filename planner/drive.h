// The planned move made one a positioner driver runs (issue 12): every joint in whole motor
// steps per segment of the model's drive rule set (models/drive.h) — holding or at least the
// least speed, within the speed change, reversing only through a stop — following the plan as
// closely as those rules allow. Collision freedom stays a property of every written step: the
// guard proves each segment and the stop that could follow it (a joint cannot halt at once).
#pragma once

#include <string>
#include <vector>

#include "planner/params.h"
#include "planner/planner.h"
#include "scenes/trajectory.h"

namespace fibertwin {

struct DriveResult {
  Trajectory trajectory;       ///< one sample per segment; on the motor step grid from the start
  int landed = 0;              ///< positioners at rest at their planned final pose (within a step)
  std::vector<int> short_ids;  ///< those the rule set's segments ran out on
  /// Largest fiber distance from the plan, at each unit's own plan time less half the smoothing
  /// window (the drive follows the plan that late, and later where its neighbours are held).
  double max_deviation_mm = 0;
  double mean_deviation_mm = 0;  ///< over positioners, each one's largest
  long guard_stops = 0;          ///< segments in which the guard made a unit brake
  double makespan_s = 0;
  double planned_makespan_s = 0;  ///< the plan's, for comparison
  /// 1, or more where units the drive left holding each other were planned again from there.
  int legs = 1;
  /// Which plan the drive followed: "plan", or (drive_in_place) "plan without compaction" or
  /// "plan at half the time step".
  std::string followed = "plan";
};

/// Follows `planned` (a trajectory for `scene`) under `scene.model.drive`, with the guard of
/// `params` (guard_clearance_mm, async_guard, threads). Deterministic for any thread count.
/// Throws InputError when the model has no drive rule set.
DriveResult drive_plan(const Scene& scene, const Trajectory& planned, const PlannerParams& params);

/// `plan --drive`: drive_plan of `planned`'s move — or, where that leaves short fibers the plan
/// reaches and the plan of `params` without compaction, or then at half the time step, drives
/// more home, of that plan, which then replaces `planned` — verified by check_trajectory
/// (collisions, ranges, speeds) and then put in its place (trajectory, makespan, clearances; a
/// converged positioner the drive leaves off its target becomes deadlocked). Throws InternalError
/// naming the first failure, leaving `planned` as it was, if the driver's move fails the check.
DriveResult drive_in_place(const Scene& scene, PlanResult& planned, const PlannerParams& params);

}  // namespace fibertwin
