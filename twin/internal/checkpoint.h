// The closed loop's checkpoint (docs/formats.md, "Twin checkpoints"): the state the loop carries
// from step to step as JSON, rewritten atomically after every step, and the samples so far in an
// append-only binary journal beside it. Doubles are written with round-trip precision.
#pragma once

// Private to twin/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_TWIN
#error "twin/internal/ is private to twin/ and its tests: include a public header"
#endif

#include <cstdio>
#include <string>
#include <vector>

#include "twin/closed_loop.h"

namespace fibertwin {

/// Per positioner, what the loop knows beyond the planner's state.
struct UnitLoopState {
  bool frozen = false;     ///< an obstacle: disabled, or seen not to follow
  int misses[2] = {0, 0};  ///< steps in a row the joint did not follow its command
  long retry_at = -1;      ///< the step at which a frozen (detected) unit is commanded again
  long backoff = 0;        ///< steps of its next quarantine
  double best = 0;         ///< the shortest time to its goal seen so far (progress)
};

struct LoopState {
  long step = 0;
  double time_s = 0;
  size_t samples = 0;               ///< in the journal
  std::vector<JointPose> hardware;  ///< the twin's joint angles (stands for the hardware)
  std::vector<UnitLoopState> units;
  DnfStepper::State stepper;
  long last_progress = 0, last_motion = 0;
  double max_tracking_error_rad = 0;
  std::vector<FaultReport> faults;
  std::vector<ContactEvent> events;  ///< compacted: what merge_events needs
  std::string stop_reason;           ///< empty while the run goes on; set once it has ended
};

/// Writes `state` to `path` atomically; `inputs` is the digest of what the run was started with.
void write_checkpoint(const std::string& path, const std::string& inputs, const LoopState& state);
/// Reads a checkpoint; throws InputError naming the file when it is unreadable, malformed, or
/// was written for other inputs or another number of positioners or faults.
LoopState read_checkpoint(const std::string& path, const std::string& inputs, size_t positioners,
                          const std::vector<Fault>& faults);

/// The samples of a run, appended (and flushed to disk) one per step.
class Journal {
 public:
  Journal(std::string path, size_t positioners);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  /// Starts an empty journal (truncating any old one).
  void start();
  /// Opens an existing journal, keeps its first `samples` samples (a kill may have left one
  /// more) and returns them; throws InputError when it holds fewer.
  Trajectory resume(size_t samples);
  /// Appends the sample `k` of `trajectory`.
  void append(const Trajectory& trajectory, size_t k);
  void remove();

 private:
  std::string path_;
  size_t n_;
  std::FILE* file_ = nullptr;
};

}  // namespace fibertwin
