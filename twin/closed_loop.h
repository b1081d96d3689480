// The closed loop: every DNF step is computed from the joint angles the twin measures (plus
// noise), and the twin executes it with its motors for one planner step. Faults are injected
// into the motors; the loop finds stuck joints from their tracking error and hands them to the
// planner as obstacles.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planner/planner.h"
#include "twin/twin.h"

namespace fibertwin {

struct Fault {
  enum class Kind { kStuck, kDisabled, kSlow };
  Kind kind = Kind::kStuck;
  int id = 0;           ///< layout id
  int joint = 0;        ///< kStuck: 0 alpha, 1 beta
  double t_s = 0;       ///< kStuck: from this time
  double fraction = 1;  ///< kSlow: the motors run at this fraction of the commanded speed
};
const char* fault_kind_name(Fault::Kind kind);

/// Parses `--stuck ID:JOINT:T` (JOINT alpha or beta), `--slow ID:FRACTION`, `--disable ID`;
/// throws InputError (kUsage) naming the flag.
Fault parse_fault_flag(Fault::Kind kind, const std::string& text);
/// Reads a faults JSON file: {"faults": [{"kind": "stuck", "id": 12, "joint": "beta",
/// "t_s": 3.0}, {"kind": "disabled", "id": 7}, {"kind": "slow", "id": 9, "fraction": 0.5}]}.
std::vector<Fault> read_faults(const std::string& path);

struct ClosedLoopOptions {
  TwinOptions twin;
  int substeps_per_step = 5;  ///< physics steps per planner step
  double noise_deg = 0;       ///< sigma of the Gaussian noise on every measured angle
  uint64_t seed = 1;
  double detect_deg = 0.05;  ///< a joint this far behind its command may be stuck
  std::vector<Fault> faults;
};

/// What became of one injected fault.
struct FaultReport {
  Fault fault;
  bool known_at_start = false;  ///< disabled: the planner treats it as an obstacle from t = 0
  bool detected = false;        ///< the loop saw it (stuck: tracking error) and froze it
  double detected_s = 0;
  Outcome outcome = Outcome::kHeld;
  double final_error_mm = 0;  ///< 0 without a target
};

struct ClosedLoopResult {
  Trajectory trajectory;  ///< the twin's joint angles at every planner step
  std::vector<ContactEpisode> contacts, near_contacts;
  std::vector<FaultReport> faults;
  std::vector<Outcome> outcome;  ///< per positioner
  std::vector<double> final_error_mm;
  int targets = 0, converged = 0, steps = 0;
  double makespan_s = 0;
  double max_tracking_error_rad = 0;  ///< healthy joints: executed vs commanded step
  std::string stop_reason;
};

/// Runs the move of `problem` in the twin. Throws InputError for a fault on an unknown id.
ClosedLoopResult run_closed_loop(const Problem& problem, const ClosedLoopOptions& options);

/// `fibertwin twin`'s JSON report.
std::string closed_loop_report_json(const Problem& problem, const ClosedLoopResult& result,
                                    const ClosedLoopOptions& options);

}  // namespace fibertwin
