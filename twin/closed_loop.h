// The closed loop: every DNF step is computed from the joint angles the twin measures (plus
// noise), and the twin executes it with its motors for one planner step. Faults are injected
// into the motors (stuck, disabled, slow) and into the command link (dropped, delayed); the
// loop finds joints that do not follow and hands them to the planner as obstacles. With a
// checkpoint, a run killed at any moment is resumed from its last written state.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "planner/planner.h"
#include "twin/faults.h"
#include "twin/twin.h"

namespace fibertwin {

struct ClosedLoopOptions {
  TwinOptions twin;
  int substeps_per_step = 5;  ///< physics steps per planner step
  double noise_deg = 0;       ///< sigma of the Gaussian noise on every measured angle
  uint64_t seed = 1;          ///< of the noise and of the dropped and delayed commands
  double detect_deg = 0.05;   ///< a joint this far behind its command does not follow
  int detect_steps = 5;       ///< steps in a row a joint must not follow to be frozen
  double retry_s = 1.0;       ///< a frozen positioner is commanded again after this (doubling)
  std::vector<Fault> faults;
  /// Written after every step, atomically, with the samples in `checkpoint`.journal; removed
  /// when the run ends. Empty: none.
  std::string checkpoint;
  bool resume = false;  ///< continue the run of `checkpoint` (same inputs) instead of starting
  long interrupt_after_steps = 0;  ///< drills: > 0 stops the run after this many of its steps
  /// Called after each step with (step, the cap in steps, units on target); for display.
  std::function<void(long, long, int)> progress;
};

/// What became of one injected fault.
struct FaultReport {
  Fault fault;
  bool known_at_start = false;  ///< disabled: the planner treats it as an obstacle from t = 0
  bool detected = false;        ///< the loop saw the positioner not follow and froze it
  double detected_s = 0;
  int retries = 0;  ///< times the frozen positioner was commanded again
  int commands_dropped = 0, commands_delayed = 0, commands_late = 0;
  Outcome outcome = Outcome::kHeld;
  double final_error_mm = 0;  ///< 0 without a target
};

struct ClosedLoopResult {
  Trajectory trajectory;  ///< the twin's joint angles at every planner step, from t = 0
  std::vector<ContactEpisode> contacts, near_contacts;
  std::vector<FaultReport> faults;
  std::vector<Outcome> outcome;  ///< per positioner
  std::vector<double> final_error_mm;
  int targets = 0, converged = 0, steps = 0;
  double makespan_s = 0;
  double max_tracking_error_rad = 0;  ///< healthy joints: executed vs commanded step
  std::string stop_reason;
  long resumed_at_step = -1;  ///< the step a resumed run went on from; -1: a fresh run
  bool interrupted = false;   ///< stopped by interrupt_after_steps: resume it
};

/// Runs the move of `problem` in the twin, until every targeted unit that is not frozen is on
/// target, no unit has come closer to its goal for `stall_time_s`, or the cap of every move
/// (max_move_steps, planner/problem.h). Throws InputError for a fault on an unknown id, or a
/// checkpoint that is unreadable or was written for other inputs (any planner parameter, fault
/// or loop option that differs).
ClosedLoopResult run_closed_loop(const Problem& problem, const ClosedLoopOptions& options);

}  // namespace fibertwin
