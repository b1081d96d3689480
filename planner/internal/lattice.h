// A search in one positioner's own joint space, every other positioner fixed: the complete (to
// the lattice's resolution) answer where the DNF's descent stops in a local minimum. Used by the
// finishing stage (finish.h) for the few positioners the descents leave short.
#pragma once

#include <optional>
#include <vector>

#include "models/envelope.h"
#include "planner/problem.h"

namespace fibertwin {

/// One positioner's path: a pose per planner step, the first its pose now, each step within the
/// joint speed limits and the hard stops and swept clear of every obstacle by the threshold.
using StepPath = std::vector<JointPose>;

/// Is `layer`'s capsule of the motion `m` clear by `threshold` all along of `fixed`, the capsule of
/// `fixed_arm` held at `fixed_pose`?
bool motion_clear(const Motion& m, const Capsule& fixed, const JointPose& fixed_pose,
                  const Arm& fixed_arm, const EnvelopeLayer& layer, double threshold);

class LatticeSearch {
 public:
  /// Searches for `mover` of `problem` with its neighbours at `poses` as obstacles. Those marked
  /// `soft` (may be empty, else one flag per positioner) may be passed through at a cost: a path
  /// through them needs them to step aside first (touched()).
  LatticeSearch(const Problem& problem, size_t mover, const std::vector<JointPose>& poses,
                const std::vector<uint8_t>& soft = {});

  /// The quickest path on the lattice (cells of about 2° per joint, moves at full speed)
  /// from `from` to exactly `to`, or none within `max_nodes` expanded cells.
  std::optional<StepPath> path(const JointPose& from, const JointPose& to, int max_nodes) const;

  /// The nearest pose (by move time) reachable from `from` that is clear of every pose and step
  /// of `other`'s `path`, and the path there; none within `max_nodes`.
  std::optional<StepPath> park(const JointPose& from, size_t other, const StepPath& path,
                               int max_nodes) const;

  /// Is the step from `a` to `b` swept clear of every obstacle but the soft ones?
  bool clear(const JointPose& a, const JointPose& b) const;

  /// The soft obstacles some step of `path` is not clear of, in the order they are met.
  std::vector<size_t> touched(const StepPath& path) const;

 private:
  struct Obstacle {
    size_t index;
    JointPose pose;
    bool soft;
    std::vector<Capsule> capsules;  ///< per layer
  };
  // The mover's capsules at `a` and how far they may sweep on the way to `b`, per layer, into
  // from_ and sweep_, for clear_of.
  void shape(const JointPose& a, const JointPose& b) const;
  bool clear_of(const Obstacle& o, const JointPose& a, const JointPose& b) const;
  // Soft obstacles not clear of the step (a, b).
  int conflicts(const JointPose& a, const JointPose& b) const;
  struct Units {
    long a, b;
  };
  // Best-first over the lattice around `from`; `done(cell)` gives the path's last part from a
  // cell (empty: not done there) and ends the search.
  template <class Done>
  std::optional<StepPath> search(const JointPose& from, const JointPose* to, Done done,
                                 int max_nodes) const;
  // The steps of a straight move in joint space, at full speed on the slower joint; false if a
  // step is not clear (then `out` holds part of it).
  bool segment(Units a, Units b, StepPath& out) const;
  bool any_soft_ = false;
  mutable std::vector<Capsule> from_;  // scratch of shape(): one search runs on one thread
  mutable std::vector<double> sweep_;

  const Problem& problem_;
  size_t mover_;
  std::vector<Obstacle> obstacles_;
  long step_units_[2];  ///< grid units of one step at full speed, alpha and beta
  long cell_units_[2];
};

}  // namespace fibertwin
