// A plan as the move tables of the model's move-table rule set (DESI): per positioner few rows,
// each joint at the firmware's cruise or holding, the pauses keeping every unit's rows in step
// with the plan's clock, DESI's antibacklash approach at the end (3 degrees past the goal, a
// creep back), and the whole proved collision free by replaying each axis as the firmware runs
// it (ramps included).
#pragma once

#include <string>
#include <vector>

#include "scenes/move_table.h"

namespace fibertwin {

struct MoveTableExport {
  MoveTable table;
  int rounds = 0;                     ///< build-and-check rounds
  int refined = 0;                    ///< positioners given rows shorter than the first ones
  std::vector<int> backlash_skipped;  ///< ids whose antibacklash approach would have touched
  size_t rows = 0;                    ///< in all tables
  size_t max_rows = 0;                ///< of one table
  double makespan_s = 0;              ///< the replay's
  double min_clearance_mm = 0;        ///< of the replay's samples, swept, over every layer
  /// What the firmware's motion may stray from the samples' chords: the replay was checked
  /// clear by min_clearance_mm - 2 margin_mm, each envelope layer that much wider.
  double margin_mm = 0;
};

/// Rows start every few plan samples; a joint turns in a row only when the turn is long enough to
/// cruise (shorter ones wait for the next row, and the final creep takes what is left), and every
/// row waits for the slowest unit's, so the units keep the plan's order. Where the replay fails
/// `check_trajectory` with every layer widened by margin_mm, the rows of the positioners involved
/// around that time are halved, then made to creep what they would have deferred, then their
/// antibacklash approach is left out. Deterministic for any thread count. InputError (exit code
/// kCollision) naming `origin` when the plan itself fails check, or when no table within the rule
/// set keeps two units apart.
MoveTableExport export_move_table(const Scene& scene, const Trajectory& plan, int threads,
                                  const std::string& origin);

}  // namespace fibertwin
