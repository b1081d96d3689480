// The decentralized navigation function planner (paper §2, design.md §4): per step, every
// positioner descends its own potential (joint-space attraction to its goal plus the squared
// repulsion of each neighbour's elliptical zones, at two heights), under speed limits and hard
// stops; a guard then holds or shortens every move whose swept reference envelope would come
// within the hard clearance. Synchronous (double-buffered), so the result is the same for any
// number of threads; O(N) per step.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "models/envelope.h"
#include "planner/diagnose.h"
#include "planner/problem.h"
#include "scenes/trajectory.h"

namespace fibertwin {

/// The outcome of one positioner.
enum class Outcome { kConverged, kDeadlocked, kHeld, kDisabled, kUnreachable, kInfeasible };
const char* outcome_name(Outcome outcome);

struct PlanResult {
  Trajectory trajectory;
  std::vector<Outcome> outcome;          ///< per positioner
  std::vector<double> final_error_mm;    ///< fiber to target at the end (targeted ones)
  std::vector<double> min_clearance_mm;  ///< per layer, over all samples
  std::vector<int> converged_count;      ///< per sample: positioners within tolerance
  int steps = 0;
  int guard_holds = 0;  ///< moves the guard shortened or held
  int escapes = 0;      ///< retractions of stalled positioners
  int yields = 0;       ///< neighbours that stepped aside for a stalled positioner
  double makespan_s = 0;
  double plan_seconds = 0;
  std::string stop_reason;  ///< "converged", "stalled" or "time limit"
  int reverse_rounds = 0;   ///< descents from the targets back to the start (reverse strategy)
  int reverse_dropped = 0;  ///< positioners the way back left at their start, for the forward leg
  int approached = 0;       ///< positioners brought first to where the way back left them
  int parity_retries = 0;   ///< open parities the way back tried the other way
  int finished = 0;         ///< brought home by the finishing searches (finish.h)
  int stepped_aside = 0;    ///< neighbours that stepped aside for one of them
  int folded_aside = 0;     ///< of those, the ones that folded out of its way
  double compacted_s = 0;   ///< how much compaction shortened the move (compact.h)
  std::vector<size_t> walled_in;    ///< left short with no path past fixed neighbours (finish.h)
  std::string strategy_used;        ///< "reverse" or "forward" (the better of the two, see params)
  std::vector<JointPose> goal;      ///< the goal poses used (parities retried on the way back)
  std::vector<Deadlock> deadlocks;  ///< why each positioner left short is short (diagnose.h)
};

/// Called after each step with (time, converged, targets); for progress display.
using ProgressFn = std::function<void(double, int, int)>;

/// Plans the move. Throws InternalError if a state ever became non-finite or unsafe.
PlanResult plan(const Problem& problem, const ProgressFn& progress = {});

/// One DNF step on its own, for a closed loop (the twin) as for `plan`: from the poses a
/// controller measures to the poses to command one `dt` later. Each positioner descends its
/// potential, then the guard shortens or holds moves so that the swept reference envelope keeps
/// the guard clearance from the measured poses. A positioner that makes no progress for
/// `escape_time_s` retracts its beta arm on the way to its goal's alpha (the retract-rotate-extend
/// move of DESI) and then heads for its goal again, at most `max_escapes` times; with none left,
/// its nearest neighbour steps aside (make_way.h), at most `max_yields` times per neighbour.
/// `frozen[i]` (optional) marks positioners to treat as obstacles this step (a stuck joint, a
/// disabled unit).
class DnfStepper {
 public:
  explicit DnfStepper(const Problem& problem);
  std::vector<JointPose> step(const std::vector<JointPose>& measured,
                              const std::vector<bool>& frozen = {});
  /// Moves the guard cut in the last step.
  int last_cuts() const { return last_cuts_; }
  /// Did any positioner get closer to where it is heading in the last step?
  bool progressed() const { return progressed_; }
  /// Reference clearance of every [pair * layers + layer] at the poses last returned: exact,
  /// or where far()[x] a lower bound (pairs far apart are not measured; the guard decides as if
  /// every value were exact).
  const std::vector<double>& clearance() const { return clearance_; }
  const std::vector<uint8_t>& far() const { return far_; }
  /// The pairs whose clearance() entries were measured in the last step (all when all_updated).
  const std::vector<int>& updated() const { return updated_; }
  bool all_updated() const { return all_updated_; }
  /// Escapes (retractions) started so far.
  int escapes() const { return escapes_total_; }
  /// Times a neighbour stepped aside for a stuck positioner, so far.
  int yields() const { return yields_total_; }

  /// What the stepper carries from step to step, for a closed loop's checkpoint: restoring it
  /// into a stepper of the same problem continues as if it had never stopped.
  struct State {
    std::vector<JointPose> heading;
    std::vector<uint8_t> escaping;  ///< 0, kEscaping or kMakingWay
    std::vector<int> escapes, stalled_steps;
    std::vector<double> best;
    std::vector<int> yields;
    int escapes_total = 0;
    int yields_total = 0;
    long steps = 0;
  };
  static constexpr uint8_t kEscaping = 1;   ///< retracting on its way round
  static constexpr uint8_t kMakingWay = 2;  ///< stepped aside for a stuck neighbour

  /// Per pair, the repulsive gradient on each side: d φ_i / d(alpha_i, beta_i) and
  /// d φ_j / d(alpha_j, beta_j), summed over layers.
  struct PairGradient {
    double gi[2] = {0, 0};
    double gj[2] = {0, 0};
  };
  State state() const;
  /// Throws InternalError when `state` does not fit the problem.
  void restore(const State& state);

 private:
  const Problem& problem_;
  std::vector<double> clearance_;
  std::vector<uint8_t> far_;  ///< per clearance_ entry: a bound, not measured
  std::vector<int> updated_;
  bool all_updated_ = true;
  std::vector<JointPose> last_next_;
  // What the last step computed at the measured poses `posed_`: reused for the pairs whose two
  // positioners are still there (most of a field sits still for most of a move).
  std::vector<JointPose> posed_;
  std::vector<ArmFrame> frames_;
  std::vector<double> reach_;  ///< [i * layers + l]: how far layer l reaches from i's base
  std::vector<double> apart_;  ///< per pair: its bases' distance less the reach margin
  std::vector<PairGradient> grads_;
  std::vector<JointPose> heading_;  // the goal, or the retracted waypoint while escaping
  std::vector<uint8_t> escaping_;
  std::vector<int> escapes_;
  std::vector<int> yields_;
  std::vector<int> stalled_steps_;
  std::vector<double> best_;
  int last_cuts_ = 0;
  int escapes_total_ = 0;
  int yields_total_ = 0;
  long steps_ = 0;
  bool progressed_ = false;
};

/// The outcome of every positioner with its joints at `final_poses`, and (for targeted ones) the
/// distance of its fiber from the target: what plan() and the closed loop report.
void classify_outcomes(const Problem& problem, const std::vector<JointPose>& final_poses,
                       std::vector<Outcome>& outcome, std::vector<double>& final_error_mm);

/// How far the fiber of positioner i lies from its target at `pose`, mm (i must have a target).
double fiber_error_mm(const Scene& scene, size_t i, const JointPose& pose);

/// Does the fiber of positioner i lie within the model's tolerance of its target at `pose`?
bool fiber_on_target(const Scene& scene, size_t i, const JointPose& pose);

/// The fibers on their targets (fiber_on_target) at sample `k` of `trajectory`.
int fibers_on_target(const Scene& scene, const Trajectory& trajectory, size_t k);
/// The same at every sample: the report's convergence over time.
std::vector<int> fibers_on_target(const Scene& scene, const Trajectory& trajectory);

}  // namespace fibertwin
