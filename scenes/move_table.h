// Move tables (issue 12): a move as DESI's positioners run it. Per positioner a list of rows; in
// a row both joints start on the same timer tick, each turning a whole number of motor steps at
// the firmware's one cruise speed (ramped up and down) or at its creep, and the row ends with a
// pause of whole milliseconds. Replayed as the firmware runs it, checked against the model's
// move-table rule set (models/drive.h), written and read.
#pragma once

#include <string>
#include <vector>

#include "scenes/trajectory.h"
#include "scenes/waveform.h"

namespace fibertwin {

struct DriveRules;

struct MoveTable {
  std::string rules;  ///< the rule set's name ("desi-move-table")
  std::string model;  ///< the model's name
  struct Axis {
    int steps = 0;  ///< signed as the joint turns: cruise steps (ramps aside) or creep steps
    bool cruise = false;
  };
  struct Row {
    Axis axis[2];  ///< alpha (DESI's theta), beta (phi)
    int pause_ms = 0;
  };
  struct Unit {
    int id = 0;
    JointPose start;  ///< rad, where the rows count from
    std::vector<Row> rows;
    /// As a file states them (empty for a table built here); checked against the rows' own.
    std::vector<double> move_time;
  };
  std::vector<Unit> units;  ///< in layout order
};

/// The replay's sample interval: the firmware's motion is exact at every sample, and between
/// two a joint strays from the chord by at most its ramps' acceleration x interval^2 / 8, or
/// creep speed x interval / 4 (0.024 deg on DESI: a few microns at the fiber).
inline constexpr double kMoveTableSampleS = 0.005;
/// The longest move a replay takes: ten minutes, where a positioner's move takes seconds (and a
/// table within DESI's rules at most 50 rows of 65.5 s pauses).
inline constexpr double kMaxMoveTableS = 600;

/// One axis of a row: its signed turn (rad at the joint) and its time (s).
struct AxisMotion {
  double distance = 0, time_s = 0;
};
AxisMotion axis_motion(const DriveRules& rules, const MoveTable::Axis& axis);

/// How far the axis has turned `tau` s after its row began: constant acceleration over each
/// ramp, cruise between; creep at constant speed.
double axis_turned(const DriveRules& rules, const MoveTable::Axis& axis, double tau);

/// The row's move time, its slower axis (the pause follows it).
double row_move_time(const DriveRules& rules, const MoveTable::Row& row);

/// The axis for a wanted turn (rad) as DESI's posmodel quantises it: at cruise when allowed and
/// longer than the two ramps and the rule set's min_cruise, else in creep steps.
MoveTable::Axis axis_for(const DriveRules& rules, double distance, bool allow_cruise);

/// The move replayed, sampled every kMoveTableSampleS to the end of the longest table. Every
/// positioner of the scene's layout must be in `table`, and no table may run longer than
/// kMaxMoveTableS (InputError naming `origin` otherwise); fixed obstacles hold their start poses.
Trajectory move_table_trajectory(const MoveTable& table, const Scene& scene,
                                 const std::string& origin);

/// Every row that breaks the model's move-table rules: rows per table, pause length, a cruise
/// too short to cruise, a joint leaving its range after a row, a start off the scene's start
/// pose, a move time not the firmware's; tables made for another rule set or model (rule "rule
/// set"), and units the scene does not have or lacks. A violation's `segment` is the row's index.
std::vector<WaveformViolation> move_table_violations(const Scene& scene, const MoveTable& table);

/// Writes atomically, the units sorted by id, one per line, in the fields of DESI's hardware
/// tables (motor_steps_T, speed_mode_T, ..., move_time, postpause); angles in degrees.
void write_move_table(const std::string& path, const MoveTable& table, const DriveRules& rules);
/// InputError naming the file, line and field on anything malformed.
MoveTable read_move_table(const std::string& path);
/// Is `path` a move-table file (its "format" field)? False for anything else.
bool is_move_table_file(const std::string& path);

}  // namespace fibertwin
