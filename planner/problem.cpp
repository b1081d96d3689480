#include "planner/problem.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "models/envelope.h"
#include "models/error.h"
#include "planner/internal/guard.h"
#include "planner/internal/zones.h"
#include "scenes/neighbours.h"
#include "scenes/trajectory.h"
#include "scenes/validate.h"

namespace fibertwin {

const char* goal_kind_name(GoalKind kind) {
  switch (kind) {
    case GoalKind::kTarget:
      return "target";
    case GoalKind::kHold:
      return "hold";
    case GoalKind::kDisabled:
      return "disabled";
    case GoalKind::kUnreachable:
      return "unreachable";
    case GoalKind::kInfeasible:
      return "infeasible";
  }
  return "?";
}

namespace {

// Leaves out the neighbour pairs whose start contact --skip-invalid accepted: both units are
// disabled, so nothing the planner does can change their clearance.
void drop_accepted_contacts(const Scene& scene, std::vector<std::pair<int, int>>& pairs) {
  if (scene.accepted_start_contacts.empty()) return;
  std::erase_if(pairs, [&](const std::pair<int, int>& pr) {
    return accepted_start_contact(scene, pr.first, pr.second);
  });
}

// Where a unit without a target (`j`) whose start is in the way of a neighbour's goal can stand
// instead: on a grid of kParkStepDeg within its hard stops and keep-out, the pose quickest to
// reach from its start that clears every neighbour where the plan leaves it (its goal) by the
// guard clearance and a margin. Folded as it starts (its alpha turned) first, the smallest
// footprint, then with beta turned too, then with no margin; none if no pose clears at all.
// Measured on the recorded fields (docs/performance.md, "A unit without a target in the way"):
// kParkMarginMm of 2 mm (SDSS-V's envelope buffer) and folded first gave the shortest moves of
// 0.25, 1 and 2 mm, folded first or not.
constexpr double kParkStepDeg = 2.0;
constexpr double kParkMarginMm = 2.0;
std::optional<JointPose> park_pose(const Scene& s, const Problem& p, size_t j) {
  const Arm& arm = s.arms[j];
  const double step = kParkStepDeg * std::acos(-1.0) / 180;
  const long na = static_cast<long>(std::floor((arm.alpha.max - arm.alpha.min) / step)),
             nb = static_cast<long>(std::floor((arm.beta.max - arm.beta.min) / step));
  const auto quickest = [&](bool folded, double need) {
    const auto clear = [&](const JointPose& q) {
      if (!keep_out_clear(arm, q, q)) return false;
      for (int k : p.pairs_of[j])
        if (pose_clearance(s, j, q, p.other(k, j), p.goal[p.other(k, j)]) < need) return false;
      return true;
    };
    std::optional<JointPose> best;
    double best_time = 0;
    for (long a = 0; a <= na; ++a)
      for (long b = 0; b <= (folded ? 0 : nb); ++b) {
        const JointPose q{quantize_angle(arm.alpha.min + static_cast<double>(a) * step),
                          quantize_angle(folded ? s.start[j].beta
                                                : arm.beta.min + static_cast<double>(b) * step)};
        const double t = move_time(arm, s.start[j], q);
        if ((!best || t < best_time) && clear(q)) best = q, best_time = t;
      }
    return best;
  };
  const double guard = p.params.guard_clearance_mm;
  if (auto q = quickest(true, guard + kParkMarginMm)) return q;
  if (auto q = quickest(false, guard + kParkMarginMm)) return q;
  return quickest(false, guard);
}

}  // namespace

long max_move_steps(const Problem& p) {
  const double max_time = p.params.max_time_s > 0
                              ? p.params.max_time_s
                              : std::max(2 * p.lower_bound_s, p.lower_bound_s + 10);
  return static_cast<long>(std::floor(max_time / p.params.dt_s + 1e-9));
}

Problem make_problem(const Scene& scene, const PlannerParams& params) {
  Problem p;
  p.scene = &scene;
  p.params = params;
  const size_t n = scene.arms.size();
  p.goal = scene.start;
  p.kind.assign(n, GoalKind::kHold);
  p.blocked_by.assign(n, -1);
  p.parked.assign(n, 0);
  p.pairs = neighbour_pairs(scene.arms, scene.model);
  drop_accepted_contacts(scene, p.pairs);
  p.pairs_of.assign(n, {});
  for (size_t k = 0; k < p.pairs.size(); ++k) {
    p.pairs_of[p.pairs[k].first].push_back(static_cast<int>(k));
    p.pairs_of[p.pairs[k].second].push_back(static_cast<int>(k));
  }

  // The start must be collision free: the planner only ever moves from safe states.
  for (const auto& [i, j] : p.pairs)
    if (pose_clearance(scene, i, scene.start[i], j, scene.start[j]) < 0)
      throw InputError(scene.layout.origin, scene.layout.positioners[i].line,
                       "positioners " + std::to_string(scene.layout.positioners[i].id) + " and " +
                           std::to_string(scene.layout.positioners[j].id) +
                           " already collide in their start poses",
                       ExitCode::kInvalidScene);

  // Candidate final poses per positioner: the allowed parities within the hard stops.
  std::vector<std::vector<JointPose>> options(n);
  std::vector<double> priority(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!scene.layout.positioners[i].enabled) {
      p.kind[i] = GoalKind::kDisabled;
      continue;
    }
    if (scene.target_of[i] < 0) continue;
    priority[i] = scene.targets.targets[scene.target_of[i]].priority;
    for (const JointPose& pose : target_poses(scene, i))
      options[i].push_back(JointPose{quantize_angle(pose.alpha), quantize_angle(pose.beta)});
    // Faster first: the default of paper §2.1.
    std::stable_sort(options[i].begin(), options[i].end(),
                     [&](const JointPose& a, const JointPose& b) {
                       return move_time(scene.arms[i], scene.start[i], a) <
                              move_time(scene.arms[i], scene.start[i], b);
                     });
    if (options[i].empty()) {
      p.kind[i] = GoalKind::kUnreachable;
    } else {
      p.kind[i] = GoalKind::kTarget;
      p.lower_bound_s =
          std::max(p.lower_bound_s, move_time(scene.arms[i], scene.start[i], options[i][0]));
    }
  }

  // Choose the parities jointly (design.md §2): a local search over neighbour pairs that removes
  // final-pose overlaps, then prefers the faster parity. Deterministic: fixed order and rules.
  const double final_threshold = params.guard_clearance_mm;
  std::vector<int> choice(n, 0);
  auto pose_of = [&](size_t i, int c) -> JointPose {
    return p.kind[i] == GoalKind::kTarget ? options[i][c] : scene.start[i];
  };
  auto conflicts = [&](size_t i, int c) {
    int count = 0;
    for (int k : p.pairs_of[i]) {
      const size_t j = p.other(k, i);
      if (p.kind[j] == GoalKind::kUnreachable) continue;
      if (pose_clearance(scene, i, pose_of(i, c), j, pose_of(j, choice[j])) < final_threshold)
        ++count;
    }
    return count;
  };
  if (params.joint_parities) {
    for (int sweep = 0; sweep < 20; ++sweep) {
      bool changed = false;
      for (size_t i = 0; i < n; ++i) {
        if (p.kind[i] != GoalKind::kTarget || options[i].size() < 2) continue;
        const int now = conflicts(i, choice[i]);
        if (now == 0) continue;
        const int other = 1 - choice[i];
        if (conflicts(i, other) < now) {
          choice[i] = other;
          changed = true;
        }
      }
      if (!changed) break;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (p.kind[i] != GoalKind::kTarget) continue;
    p.goal[i] = options[i][choice[i]];
    if (choice[i] != 0) ++p.parity_flips;
  }
  // A pair whose final poses still overlap: the one with the lower priority (then the higher id)
  // is infeasible and holds; it is reported with its neighbour.
  for (const auto& [i, j] : p.pairs) {
    if (p.kind[i] == GoalKind::kInfeasible || p.kind[j] == GoalKind::kInfeasible) continue;
    if (p.kind[i] == GoalKind::kUnreachable || p.kind[j] == GoalKind::kUnreachable) continue;
    if (pose_clearance(scene, i, p.goal[i], j, p.goal[j]) >= final_threshold) continue;
    size_t loser = j, winner = i;
    // A disabled neighbour (or fixed obstacle) never gives way: the target is infeasible. A
    // hold may be pushed aside, so a target in its way is still tried.
    if (p.kind[j] == GoalKind::kDisabled ||
        (p.kind[i] != GoalKind::kTarget && p.kind[i] != GoalKind::kDisabled) ||
        (p.kind[i] == GoalKind::kTarget && p.kind[j] == GoalKind::kTarget &&
         priority[i] < priority[j]))
      std::swap(loser, winner);
    if (p.kind[loser] != GoalKind::kTarget) continue;  // a hold is in the way
    p.kind[loser] = GoalKind::kInfeasible;
    p.blocked_by[loser] = scene.layout.positioners[winner].id;
    p.goal[loser] = scene.start[loser];
  }

  // A unit without a target that stands in the way of a neighbour's goal is given a place clear
  // of every neighbour's goal, and goes there as the others go to their targets: the way back
  // then plans it with them, instead of the finishing searches pushing it aside at the end (an
  // SDSS-V plate's robot without a fiber sat where a neighbour's target pose reaches).
  for (size_t j = 0; j < n; ++j) {
    if (p.kind[j] != GoalKind::kHold) continue;
    bool in_way = false;
    for (int k : p.pairs_of[j]) {
      const size_t i = p.other(k, j);
      in_way = in_way || (p.kind[i] == GoalKind::kTarget &&
                          pose_clearance(scene, i, p.goal[i], j, p.goal[j]) < final_threshold);
    }
    if (!in_way) continue;
    if (const auto q = park_pose(scene, p, j)) {
      p.goal[j] = *q;
      p.kind[j] = GoalKind::kTarget;
      p.parked[j] = 1;
    }
  }

  // Priorities (paper §2.4): rank by the target's priority, then the longer move, then id; the
  // higher the rank, the smaller the avoidance zone.
  std::vector<double> remaining(n, 0);
  for (size_t i = 0; i < n; ++i) remaining[i] = move_time(scene.arms[i], scene.start[i], p.goal[i]);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (priority[a] != priority[b]) return priority[a] > priority[b];
    if (remaining[a] != remaining[b]) return remaining[a] > remaining[b];
    return scene.layout.positioners[a].id < scene.layout.positioners[b].id;
  });
  p.rank.assign(n, 0);
  p.avoid.assign(n, params.avoid_max);
  for (size_t r = 0; r < n; ++r) {
    p.rank[order[r]] = static_cast<int>(r);
    const double f = n > 1 ? static_cast<double>(r) / static_cast<double>(n - 1) : 0.0;
    p.avoid[order[r]] = params.priorities
                            ? params.avoid_min + (params.avoid_max - params.avoid_min) * f
                            : params.avoid_max;
  }

  // Zones and, per pair and layer, the weighted distance at both goals: the repulsion of a pair
  // never acts at the pair's own final configuration, so converged positioners stay converged.
  p.zones = make_zones(scene.model, params.zone_margin_mm);
  const size_t layers = scene.model.layers.size();
  p.final_weighted.resize(p.pairs.size() * layers);
  for (size_t k = 0; k < p.pairs.size(); ++k) {
    const auto [i, j] = p.pairs[k];
    for (size_t l = 0; l < layers; ++l)
      p.final_weighted[k * layers + l] = std::sqrt(
          weighted_distance_sq(scene.arms[i], p.goal[i], scene.arms[j], p.goal[j], p.zones[l]));
  }
  return p;
}

}  // namespace fibertwin
