// Several in each other's way, where no few of them can step aside to places off the path of the
// one left short, nor two pass moving together: those in the way fold their beta arms where their
// alphas stand, one after another, the one left short goes home among them, and they unfold again
// (docs/method.md, "Through the fold"). Folded, an arm keeps to a small disc round its base that
// no folded neighbour's reaches, so the folds seldom wait on each other.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <optional>
#include <utility>
#include <vector>

#include "planner/internal/lattice.h"
#include "planner/problem.h"

namespace fibertwin {

/// The beta angle at which `arm` folds: its datum, on the trajectory file's grid.
double folded_beta(const Arm& arm);

/// The way back of `j`, which stepped aside for another, from `from` among the poses `back`
/// searches: to its own goal where `short_of` marks it and that is reached, else to where it
/// stood in `poses`. None if neither is reached within `max_nodes` expanded cells.
std::optional<StepPath> way_back(const LatticeSearch& back, size_t j, const JointPose& from,
                                 const std::vector<JointPose>& poses,
                                 const std::vector<JointPose>& goal,
                                 const std::vector<uint8_t>& short_of, int max_nodes);

/// Paths, in the order they run, each searched among the poses the ones before it leave: the
/// movable positioners of `group` that stand in the way fold, `i` goes from its pose in `poses`
/// to `goal[i]`, and the folded unfold in the opposite order, to their own goals where `short_of`
/// marks them and those are reached, else to where they were (one without a target, or short of
/// it anyway, may stay folded). Each search expands at most `max_nodes` cells. None if `i` finds
/// no way, or one with a target to return to cannot.
std::optional<std::vector<std::pair<size_t, StepPath>>> fold_aside(
    const Problem& problem, size_t i, const std::vector<size_t>& group,
    const std::vector<JointPose>& poses, const std::vector<JointPose>& goal,
    const std::vector<uint8_t>& short_of, int max_nodes);

}  // namespace fibertwin
