// A search in one positioner's own joint space, every other positioner fixed: the complete (to
// the lattice's resolution) answer where the DNF's descent stops in a local minimum. Used by the
// finishing stage (finish.h) for the few positioners the descents leave short.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <cstdlib>
#include <functional>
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

/// One positioner's joint lattice: poses in whole units of the trajectory file's 1e-6° grid (so
/// every pose a search writes is exactly what the file holds), steps a hair under full speed, cells
/// of whole steps of about 2° per joint, and its hard stops.
struct JointGrid {
  struct Units {
    long a, b;
  };
  JointGrid(const Problem& problem, size_t mover);
  static Units units(const JointPose& q);
  static JointPose pose(Units u);
  /// Steps of the straight move from `a` to `b` at full speed on the slower joint: also a lower
  /// bound on any path's.
  long steps(Units a, Units b) const;
  /// The pose after `k` of the `steps` steps from `a` to `b`.
  static JointPose along(Units a, Units b, long k, long steps);
  /// The cells around `origin` within the hard stops, in row-major order of (alpha, beta).
  struct Window {
    Units origin;
    long first[2], count[2];  ///< offset (in cells) of the first row and column, and their numbers
    long cells() const { return count[0] * count[1]; }
    long home() const { return -first[0] * count[1] - first[1]; }  ///< the origin's cell
    Units at(long c, const JointGrid& g) const {
      return {origin.a + (first[0] + c / count[1]) * g.cell[0],
              origin.b + (first[1] + c % count[1]) * g.cell[1]};
    }
  };
  /// None if `origin` is outside the hard stops.
  std::optional<Window> window(Units origin) const;
  /// Is `u` within one cell of `goal` on each joint (a straight move joins them)?
  bool near(Units u, Units goal) const {
    return std::abs(goal.a - u.a) <= cell[0] && std::abs(goal.b - u.b) <= cell[1];
  }
  long step[2];       ///< grid units of one step at full speed, alpha and beta
  long cell[2];       ///< grid units of one cell
  long lo[2], hi[2];  ///< the hard stops, inclusive (a positioner folded at its datum sits on one)
};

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
  /// of `other`'s `path` and that `accept` takes (when given), and the path there; none within
  /// `max_nodes`.
  std::optional<StepPath> park(const JointPose& from, size_t other, const StepPath& path,
                               int max_nodes,
                               const std::function<bool(const JointPose&)>& accept = {}) const;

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
  using Units = JointGrid::Units;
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
  JointGrid grid_;
};

}  // namespace fibertwin
