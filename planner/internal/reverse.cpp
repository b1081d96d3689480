#include "planner/internal/reverse.h"

#include <cmath>

#include "planner/internal/guard.h"
#include "planner/internal/zones.h"
#include "scenes/trajectory.h"

namespace fibertwin {

namespace {
void final_configuration(Problem& q) {
  const Scene& s = *q.scene;
  const size_t layers = q.zones.size();
  for (size_t k = 0; k < q.pairs.size(); ++k) {
    const auto [i, j] = q.pairs[k];
    for (size_t l = 0; l < layers; ++l)
      q.final_weighted[k * layers + l] =
          std::sqrt(weighted_distance_sq(s.arms[i], q.goal[i], s.arms[j], q.goal[j], q.zones[l]));
  }
}
}  // namespace

std::unique_ptr<Reversed> reversed_problem(const Problem& forward,
                                           const std::vector<JointPose>& from,
                                           const std::vector<JointPose>& to,
                                           const std::vector<uint8_t>& frozen) {
  auto r = std::make_unique<Reversed>();
  r->scene = *forward.scene;
  r->problem = forward;
  Scene& s = r->scene;
  Problem& q = r->problem;
  q.scene = &s;
  const size_t n = forward.size();
  q.params.beta_first = true;
  q.params.max_yields = forward.params.reverse_yields;
  q.params.arrival_stall_s = forward.params.reverse_arrival_stall_s;
  for (size_t i = 0; i < n; ++i) {
    const JointPose home = to[i];
    s.start[i] = from[i];
    q.goal[i] = home;
    // Only a positioner that has somewhere to go back from is sent; the rest hold where they are.
    const bool away = from[i].alpha != home.alpha || from[i].beta != home.beta;
    if (q.kind[i] == GoalKind::kTarget && !away) q.kind[i] = GoalKind::kHold;
    if (frozen[i] && q.kind[i] != GoalKind::kDisabled) q.kind[i] = GoalKind::kDisabled;
  }
  final_configuration(q);
  return r;
}

Problem with_goals(const Problem& forward, const std::vector<JointPose>& goals) {
  Problem a = forward;
  a.goal = goals;
  final_configuration(a);
  return a;
}

Problem approach_problem(const Problem& forward, const std::vector<uint8_t>& moving,
                         const std::vector<JointPose>& goals) {
  Problem a = forward;
  a.params.max_yields = forward.params.reverse_yields;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a.kind[i] == GoalKind::kDisabled) continue;
    if (moving[i]) {
      a.kind[i] = GoalKind::kTarget;
      a.goal[i] = goals[i];
    } else {
      a.kind[i] = GoalKind::kDisabled;
      a.goal[i] = {quantize_angle(a.scene->start[i].alpha), quantize_angle(a.scene->start[i].beta)};
    }
  }
  final_configuration(a);
  return a;
}

Problem restricted_problem(const Problem& forward, const std::vector<uint8_t>& sent) {
  Problem a = forward;
  a.params.max_yields = forward.params.reverse_yields;
  for (size_t i = 0; i < a.size(); ++i)
    if (!sent[i] && a.kind[i] != GoalKind::kDisabled) {
      a.kind[i] = GoalKind::kDisabled;
      a.goal[i] = {quantize_angle(a.scene->start[i].alpha), quantize_angle(a.scene->start[i].beta)};
    }
  final_configuration(a);
  return a;
}

std::vector<int> close_pairs(const Problem& problem, const std::vector<JointPose>& poses,
                             double threshold) {
  std::vector<double> clearance;
  pair_clearances(problem, poses, clearance);
  const size_t layers = problem.scene->model.layers.size();
  std::vector<int> out;
  for (size_t k = 0; k < problem.pairs.size(); ++k)
    for (size_t l = 0; l < layers; ++l)
      if (clearance[k * layers + l] < threshold) {
        out.push_back(static_cast<int>(k));
        break;
      }
  return out;
}

}  // namespace fibertwin
