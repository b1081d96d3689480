// Decollision: a move that separates positioners whose envelopes already overlap at the start
// (after a power cut or a manual move), with the least motion, before any plan can begin.
#pragma once

#include <string>
#include <vector>

#include "planner/params.h"
#include "scenes/trajectory.h"

namespace fibertwin {

/// How much deeper than at the start an overlap may get while it separates, mm: the swept proof
/// cannot certify a clearance exactly equal to its starting value (docs/method.md,
/// "Decollision"). `check --separating` allows the same.
inline constexpr double kSeparatingSlackMm = 2e-3;

struct DecollideResult {
  struct Pair {
    int id_a = 0, id_b = 0;         ///< layout ids, id_a < id_b
    double start_clearance_mm = 0;  ///< the smallest over the layers (< 0: overlap depth)
    double final_clearance_mm = 0;
  };
  struct Moved {
    int id = 0;
    double alpha_deg = 0, beta_deg = 0;  ///< the signed change of each joint
  };
  Trajectory trajectory;        ///< from the start poses to the separated ones
  std::vector<JointPose> end;   ///< per positioner: where the trajectory leaves it
  std::vector<Pair> touching;   ///< the pairs that overlap at the start, by ids
  std::vector<Pair> remaining;  ///< those still overlapping at the end
  std::vector<Moved> moved;     ///< by id
  bool separated() const { return remaining.empty(); }
};

/// Separates the pairs of `scene` whose start poses overlap. A touching positioner moves
/// straight in joint space at its speed limits to the pose of least move time (on a 0.5° grid
/// within ±90° of each joint) that clears every neighbour, as they stand, by
/// `params.guard_clearance_mm`; on the way an overlapping pair never gets deeper (by more than
/// kSeparatingSlackMm) and, once apart, never touches again, and no other pair touches. The
/// quickest go first, with every other whose unit is no neighbour of one moving; a positioner
/// that cannot get clear alone waits for its neighbours to move, and what none frees is listed in
/// `remaining`. Disabled positioners never move. Deterministic.
DecollideResult decollide(const Scene& scene, const PlannerParams& params);

}  // namespace fibertwin
