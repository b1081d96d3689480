// The step-safety guard: makes collision freedom a property of the planner (design.md §4).
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <algorithm>
#include <cstdint>
#include <vector>

#include "models/envelope.h"
#include "planner/problem.h"
#include "scenes/validate.h"  // pose_clearance

namespace fibertwin {

/// Given the safe current poses and each positioner's proposed next pose, shortens (to half) and
/// then holds moves until every neighbour pair's linearly interpolated motion keeps its reference
/// envelope clearance at or above the guard clearance (with params.async_guard: for any timing of
/// the two moves, swept_apart). Holding everyone is safe, so this always
/// ends. `next` is overwritten with the accepted poses; returns the number of moves cut.
/// `clearance` holds [pair * layers + layer] at the current poses and is updated to `next`.
/// With `far` (one flag per entry), an entry whose capsules' centres prove it at least
/// kFarClearanceMm is kept as that bound, flagged, instead of measured (a third of a plan's time
/// went to measuring pairs far apart); the guard measures a flagged entry when the bound is not
/// enough, so it decides as with every value exact.
/// `updated` (optional) receives the pairs whose entries were measured again (increasing).
int guard_step(const Problem& problem, const std::vector<JointPose>& current,
               std::vector<JointPose>& next, std::vector<double>& clearance,
               std::vector<uint8_t>* far = nullptr, std::vector<int>* updated = nullptr);

/// The bound kept for a pair far apart on a layer (guard_step's `far`), mm.
inline constexpr double kFarClearanceMm = 2.0;

/// The exact clearance of pair `k` on layer `l` at `poses` (what an entry kept as a bound is).
double exact_pair_clearance(const Problem& problem, const std::vector<JointPose>& poses, size_t k,
                            size_t l);

/// The guard's rule for one pair over one sample interval: every layer's capsules clear by the
/// guard clearance at the start (`fa`, `fb`: the frames of the motions' first poses) and all
/// along the two linear moves (for any timing of the two under params.async_guard).
bool pair_step_clear(const Problem& problem, const Motion& a, const ArmFrame& fa, const Motion& b,
                     const ArmFrame& fb);

/// One motion's part of the guard's rule, per layer: its capsule at the first pose and its
/// sweep_bound. Kept by those that check one motion against many (the timed search checks each
/// step of its own against every neighbour at many times).
struct MotionShape {
  const Capsule* capsules;  ///< per layer
  const double* sweeps;     ///< per layer
};

/// pair_step_clear with the two motions' shapes given: the same answer.
bool pair_step_clear(const Problem& problem, const Motion& a, const ArmFrame& fa, MotionShape sa,
                     const Motion& b, const ArmFrame& fb, MotionShape sb);

/// The reference-envelope clearance of every pair and layer at `poses`.
void pair_clearances(const Problem& problem, const std::vector<JointPose>& poses,
                     std::vector<double>& clearance);

/// `clearance`, the pair_clearances at `from`, made those at `to`: only the pairs with a member
/// that moved are measured again (the same values as pair_clearances at `to`).
/// Entry `x` of `clearance` (at `poses`, with guard_step's `far` flags) counted into `least`, the
/// smallest per layer: a bound only where it could be the least, and then measured.
inline void count_least(const Problem& problem, const std::vector<JointPose>& poses,
                        const std::vector<double>& clearance, const std::vector<uint8_t>& far,
                        size_t x, std::vector<double>& least) {
  const size_t layers = least.size();
  double& l = least[x % layers];
  if (clearance[x] < l)
    l = far[x] ? std::min(l, exact_pair_clearance(problem, poses, x / layers, x % layers))
               : clearance[x];
}

/// With `far`, entries far apart are kept as the bound (guard_step); `updated` receives the
/// pairs measured again.
void update_clearances(const Problem& problem, const std::vector<JointPose>& from,
                       const std::vector<JointPose>& to, std::vector<double>& clearance,
                       std::vector<uint8_t>* far = nullptr, std::vector<int>* updated = nullptr);

}  // namespace fibertwin
