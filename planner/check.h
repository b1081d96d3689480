// An independent re-verification of any trajectory against a scene: sweeps the linearly
// interpolated motion of every neighbour pair with the reference envelope, and checks
// convergence, speeds, joint ranges and the start pose (what `fibertwin check` prints).
#pragma once

#include <string>
#include <vector>

#include "scenes/trajectory.h"

namespace fibertwin {

struct CheckResult {
  struct Collision {
    int id_a = 0, id_b = 0;
    std::string layer;
    double t_s = 0;           ///< when the clearance is smallest
    double clearance_mm = 0;  ///< < 0: overlap depth
  };
  struct Violation {
    int id = 0;
    std::string what;  ///< "alpha speed", "beta range", "start pose", ...
    double t_s = 0;
    double value = 0, limit = 0;
  };
  std::vector<Collision> collisions;  ///< one per colliding pair and layer
  /// With `any_timing`: per pair and layer, the first interval whose two moves are not proved
  /// apart for every timing within it (clearance: the worse of the two extreme skews, one unit
  /// at the end of its move while the other has not started).
  std::vector<Collision> timing_collisions;
  std::vector<Violation> violations;
  std::vector<std::string> layer_names;
  std::vector<double> min_clearance_mm;  ///< per layer, swept, to within 1e-4 mm
  int targets = 0, converged = 0;
  std::vector<int> unconverged_ids;
  double makespan_s = 0;
  bool to_datum = false;  ///< checked as a way back (CheckGoal::kDatum)
  int at_datum = 0;       ///< then: the positioners that end at their datum

  bool ok() const { return collisions.empty() && violations.empty() && timing_collisions.empty(); }
};

/// Where a checked move must end.
enum class CheckGoal {
  kTargets,  ///< starts at the scene's start poses; converged counts the fibers on target
  kDatum,    ///< a way back: starts where a move left the positioners (anywhere in range) and
             ///< every positioner must end at its datum, the scene's start pose ("datum" else)
};

/// Verifies `trajectory` for `scene`. Deterministic for any `threads`. With `any_timing`, also
/// that every step stays clear whatever the timing of each pair's two moves within it (what
/// `plan --async-guard` promises, for electronics that may start, stop or lose one unit's step).
/// With `separating` (a move of `fibertwin decollide`), a pair whose envelopes overlap at the
/// start is no collision while it comes apart: it may not get deeper (by more than
/// kSeparatingSlackMm), and once a sample finds it apart it is checked as any pair; one still
/// touching at the end is a violation.
CheckResult check_trajectory(const Scene& scene, const Trajectory& trajectory, int threads = 1,
                             bool any_timing = false, CheckGoal goal = CheckGoal::kTargets,
                             bool separating = false);

/// The first collision or violation of `c` in words, for a message ("positioners 3 and 4
/// collide at 1.250000 s", "positioner 7: alpha speed at 0.300000 s"); empty when it has neither.
std::string first_problem(const CheckResult& c);

/// A plan a driver's form is made from must pass check: InputError (exit code kCollision) naming
/// `origin` and the first problem otherwise ("the plan fails check (...); nothing written").
void require_passes_check(const Scene& scene, const Trajectory& plan, int threads,
                          const std::string& origin);

}  // namespace fibertwin
