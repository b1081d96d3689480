#include "planner/internal/fold_through.h"

#include <algorithm>

#include "models/units.h"

namespace fibertwin {

double folded_beta(const Arm& arm) {
  return quantize_angle(arm.beta.datum);
}

std::optional<StepPath> way_back(const LatticeSearch& back, size_t j, const JointPose& from,
                                 const std::vector<JointPose>& poses,
                                 const std::vector<JointPose>& goal,
                                 const std::vector<uint8_t>& short_of, int max_nodes) {
  std::optional<StepPath> path;
  if (short_of[j]) path = back.path(from, goal[j], max_nodes);
  if (!path) path = back.path(from, poses[j], max_nodes);
  return path;
}

std::optional<std::vector<std::pair<size_t, StepPath>>> fold_aside(
    const Problem& p, size_t i, const std::vector<size_t>& group,
    const std::vector<JointPose>& poses, const std::vector<JointPose>& goal,
    const std::vector<uint8_t>& short_of, int max_nodes) {
  const Scene& s = *p.scene;
  std::vector<std::pair<size_t, StepPath>> out;
  std::vector<JointPose> now = poses;
  // Folds, in passes: one whose fold waits on another's goes after it.
  std::vector<size_t> folded, pending;
  std::vector<uint8_t> in_group(p.size(), 0);
  for (size_t x : group)
    if (x != i && p.movable(x)) pending.push_back(x), in_group[x] = 1;
  in_group[i] = 1;
  const auto folded_here = [&](size_t x) {
    return JointPose{now[x].alpha, folded_beta(s.arms[x])};
  };
  // Each of `list` tried in turn, again while any succeeds; `list` keeps those that never did.
  const auto in_passes = [](std::vector<size_t>& list, const auto& try_one) {
    for (bool progress = true; progress && !list.empty();) {
      progress = false;
      std::vector<size_t> later;
      for (size_t x : list) {
        if (try_one(x))
          progress = true;
        else
          later.push_back(x);
      }
      list = std::move(later);
    }
  };
  const auto fold = [&](size_t x) {
    const JointPose in = folded_here(x);
    if (in == now[x]) return true;
    auto path = LatticeSearch(p, x, now).path(now[x], in, max_nodes);
    if (!path) return false;
    now[x] = in;
    if (x != i) folded.push_back(x);
    out.emplace_back(x, std::move(*path));
    return true;
  };
  const auto passes = [&] { in_passes(pending, fold); };
  passes();
  // Where some cannot fold, i may stand in their way: it folds first too.
  if (!pending.empty() && fold(i)) passes();
  // Or others beyond the group do: those their fold passes through fold first, where they can.
  if (!pending.empty()) {
    std::vector<uint8_t> soft(p.size(), 0);
    for (size_t x = 0; x < p.size(); ++x) soft[x] = !in_group[x] && p.movable(x);
    for (size_t x : std::vector<size_t>(pending)) {
      const LatticeSearch through(p, x, now, soft);
      if (auto path = through.path(now[x], folded_here(x), max_nodes))
        for (size_t y : through.touched(*path))
          if (!in_group[y] && fold(y)) in_group[y] = 1;
    }
    passes();
  }
  auto mine = LatticeSearch(p, i, now).path(now[i], goal[i], max_nodes);
  if (!mine) return std::nullopt;
  now[i] = goal[i];
  out.emplace_back(i, std::move(*mine));
  // Unfolds, last folded first, in passes likewise.
  std::reverse(folded.begin(), folded.end());
  in_passes(folded, [&](size_t x) {
    std::optional<StepPath> path =
        way_back(LatticeSearch(p, x, now), x, now[x], poses, goal, short_of, max_nodes);
    if (!path) return false;
    now[x] = path->back();
    out.emplace_back(x, std::move(*path));
    return true;
  });
  for (size_t x : folded)
    if (p.kind[x] == GoalKind::kTarget && !short_of[x]) return std::nullopt;
  return out;
}

}  // namespace fibertwin
