// What the planner needs that never changes during a move: per-positioner goals (with the parity
// chosen), the neighbour pairs, zone shapes and priorities. Built once from a Scene.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "planner/params.h"
#include "planner/zone.h"
#include "scenes/scene.h"

namespace fibertwin {

/// Why a positioner is not sent to a target.
enum class GoalKind {
  kTarget,       ///< goes to its target
  kHold,         ///< no target: holds its start pose (and makes way when pushed)
  kDisabled,     ///< never moves: an obstacle
  kUnreachable,  ///< its target is outside the hard stops in every allowed parity
  kInfeasible,   ///< its final pose overlaps a neighbour's in every parity (design.md §2)
};
const char* goal_kind_name(GoalKind kind);

struct Problem {
  const Scene* scene = nullptr;
  PlannerParams params;
  std::vector<JointPose> goal;  ///< per positioner
  std::vector<GoalKind> kind;
  std::vector<int> blocked_by;  ///< for kInfeasible: the neighbour's id
  /// A unit without a target whose start is in the way of a neighbour's goal, given a place
  /// clear of every neighbour's goal (its `goal`): it goes there as to a target (kind kTarget),
  /// but has no fiber to bring home (its outcome is kHeld).
  std::vector<uint8_t> parked;
  std::vector<double> avoid;  ///< D_i, the avoidance zone size (priority)
  std::vector<int> rank;      ///< 0 = highest priority
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::vector<int>> pairs_of;  ///< per positioner: its pair indices, sorted
  std::vector<Zone> zones;                 ///< per layer
  std::vector<double> final_weighted;      ///< [pair * layers + layer]: x at both goals
  double lower_bound_s = 0;
  int parity_flips = 0;  ///< open parities changed by the joint choice

  size_t size() const { return goal.size(); }
  bool movable(size_t i) const { return kind[i] != GoalKind::kDisabled; }
  /// Sent to a target of its own (not a parked unit's place).
  bool targeted(size_t i) const {
    return kind[i] == GoalKind::kTarget && (parked.empty() || !parked[i]);
  }
  /// The other positioner of pair `k`, of which `i` is one.
  size_t other(int k, size_t i) const {
    const auto [a, b] = pairs[static_cast<size_t>(k)];
    return static_cast<size_t>(a) == i ? static_cast<size_t>(b) : static_cast<size_t>(a);
  }
};

/// Builds the problem; throws InputError (kInvalidScene) if the start poses already collide
/// (except the pairs in Scene::accepted_start_contacts, which it leaves out). A target no
/// allowed parity reaches is GoalKind::kUnreachable: make_plannable (scenes/validate.h) refuses
/// or drops those, as `fibertwin plan` does.
Problem make_problem(const Scene& scene, const PlannerParams& params);

/// The cap of every move, planned (plan()) or run in the twin's closed loop: `params.max_time_s`
/// where it is given, else the longer of 2 x the lower bound and the bound + 10 s, in whole steps
/// of `params.dt_s`.
long max_move_steps(const Problem& problem);

}  // namespace fibertwin
