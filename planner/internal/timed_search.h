// A search in one positioner's joint space and in time, around its neighbours as they move: where
// the lattice search (lattice.h) plans among the neighbours as they stand at the end of the move,
// this one may pass before they arrive, and wait for them to pass. The finishing stage (finish.h)
// tries it first for each positioner the descents leave short: it arrives when the way opens, not
// after everyone has stopped.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <functional>
#include <optional>
#include <vector>

#include "planner/internal/lattice.h"
#include "planner/problem.h"
#include "scenes/trajectory.h"

namespace fibertwin {

class TimedSearch {
 public:
  /// Where positioner `who` is at sample `k`.
  using PoseOf = std::function<JointPose(size_t who, long k)>;
  /// Searches for `mover` of `problem` among its neighbours moving as `pose_of` has them for
  /// `samples` samples, each holding its last pose after.
  TimedSearch(const Problem& problem, size_t mover, long samples, const PoseOf& pose_of);
  /// The same with the neighbours moving as `trajectory` has them.
  TimedSearch(const Problem& problem, size_t mover, const Trajectory& trajectory);

  /// The earliest arrival on the lattice from `from`, held until sample `start`, at exactly `to`,
  /// from where holding keeps clear of every neighbour to the end: the poses from sample `start`
  /// on (waits included), every step clear of every neighbour's step by the guard's rule
  /// (pair_step_clear). None if it cannot arrive by sample `max_end`, or within `max_nodes`
  /// expanded states (`spent`, if given, receives how many it expanded).
  std::optional<StepPath> path(const JointPose& from, long start, const JointPose& to, long max_end,
                               int max_nodes, int* spent = nullptr) const;

  /// Does `path`, started at sample `start` (its first pose held until then is not checked), keep
  /// the guard's rule with every neighbour at every step, and holding its last pose to the end?
  bool follows(const StepPath& path, long start) const;

  /// A run of samples [first, last] at which the mover may stand in a pose: it may hold there
  /// from any of them to any later one (it must leave at `last` if that is not kForever).
  struct Interval {
    long first, last;
  };
  static constexpr long kForever = 1L << 40;
  /// The safe intervals of `pose` from sample `from` on, in order (the last reaches kForever if
  /// its neighbours' final poses leave it room).
  std::vector<Interval> safe_intervals(const JointPose& pose, long from = 0) const;

 private:
  using Units = JointGrid::Units;
  struct Neighbour {
    size_t index;
    std::vector<JointPose> poses;  // per sample
    std::vector<ArmFrame> frames;
    // [sample * layers + layer]: its capsule, and the sweep_bound of its step to the next sample.
    std::vector<Capsule> capsules;
    std::vector<double> sweeps;
    // Per layer: how far its capsule may have moved, summed over the steps before each sample.
    std::vector<std::vector<double>> swept;
    std::vector<double> reach;  // per layer: the farthest its capsule reaches from its base
    // Per layer: a disc holding its capsule at every sample, grown by the most its capsule may
    // move in one step (so a pose that clears it needs no look at the samples at all).
    std::vector<Vec2> hull_centre;
    std::vector<double> hull_radius;
  };
  // path(), counting the states it expands in `expanded`.
  std::optional<StepPath> search(const JointPose& from, long start, const JointPose& to,
                                 long max_end, int max_nodes, int& expanded) const;
  // The mover's steps along a path, each with its part of the guard's rule (MotionShape), made
  // once for every time the path is tried at (a blocked move is tried at many departures).
  struct Steps {
    StepPath poses;
    std::vector<ArmFrame> frames;   // per step, at its first pose
    std::vector<Capsule> capsules;  // [step * layers + layer]
    std::vector<double> sweeps;
    bool keep_out = true;  // every step out of the mover's keep-out
  };
  // The rest of `out` made from its poses.
  void shape(Steps& out) const;
  // The straight move from `a` to `b` at full speed.
  void shape(Units a, Units b, Steps& out) const;
  // Are the steps, the first over samples k to k + 1, each clear of every neighbour's?
  bool steps_clear(const Steps& steps, long k) const;

  const Problem& problem_;
  size_t mover_;
  JointGrid grid_;
  std::vector<Neighbour> near_;
  long last_ = 0;  // the last sample: every neighbour holds its pose from here on
};

}  // namespace fibertwin
