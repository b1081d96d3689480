// Faults injected into the twin's motors and command link, from flags or a JSON file
// (docs/formats.md, "Faults"). The planner knows only what it is told (disabled units) or what
// the closed loop detects (a joint that does not follow).
#pragma once

#include <string>
#include <vector>

namespace fibertwin {

struct Fault {
  enum class Kind { kStuck, kDisabled, kSlow, kDropped, kDelayed };
  Kind kind = Kind::kStuck;
  int id = 0;              ///< layout id
  int joint = 0;           ///< kStuck: 0 alpha, 1 beta
  double t_s = 0;          ///< kStuck, kDropped, kDelayed: from this time
  double fraction = 1;     ///< kSlow: the motors run at this fraction of the commanded speed
  double probability = 0;  ///< kDropped: each step's command is lost with this probability
  double delay_s = 0;      ///< kDelayed: each command arrives up to this late (uniform); one
                           ///< later than its step is discarded by the drive
};
const char* fault_kind_name(Fault::Kind kind);

/// Parses `--stuck ID:JOINT:T` (JOINT alpha or beta), `--slow ID:FRACTION`, `--disable ID`,
/// `--drop ID:PROBABILITY`, `--delay ID:SECONDS`; throws InputError (kUsage) naming the flag.
Fault parse_fault_flag(Fault::Kind kind, const std::string& text);
/// Reads a faults JSON file: {"faults": [{"kind": "stuck", "id": 12, "joint": "beta",
/// "t_s": 3.0}, {"kind": "disabled", "id": 7}, {"kind": "slow", "id": 9, "fraction": 0.5},
/// {"kind": "dropped", "id": 4, "probability": 0.3, "t_s": 1}, {"kind": "delayed", "id": 5,
/// "delay_s": 0.03}]}. Throws InputError naming the file, the entry and the key.
std::vector<Fault> read_faults(const std::string& path);

}  // namespace fibertwin
