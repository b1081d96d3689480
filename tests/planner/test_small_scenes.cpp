// Small scenes with a known answer: the behaviours the paper describes.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/envelope.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/internal/guard.h"
#include "planner/internal/make_way.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "scenes/validate.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

constexpr double kDeg = std::numbers::pi / 180;
constexpr double kPitch = 25.2587;

LayoutEntry unit(int id, Vec2 base, std::optional<JointPose> start = std::nullopt,
                 bool enabled = true) {
  return testing::layout_entry(id, base, start, enabled);
}

using testing::target;

Scene scene_of(std::vector<LayoutEntry> units, std::vector<Target> targets) {
  return testing::moons_scene(std::move(units), std::move(targets));
}

double fiber_error(const Scene& s, const Trajectory& tr, size_t sample, size_t i) {
  return (fiber_position(s.arms[i], tr.pose(sample, i)) -
          s.targets.targets[s.target_of[i]].position)
      .norm();
}

TEST(SmallScenes, AMoveOfManyTurnsInOneIntervalIsNotCertifiedAndEndsQuickly) {
  // Found by fuzz_trajectory (kept in tests/fuzz_regressions/trajectory): an alpha of 1.5e9
  // degrees for one sample made the swept checker bisect for minutes. Now it stops at its
  // evaluation budget, counts the pair at the lower bound and says it could not verify.
  const Scene s = scene_of({unit(1, {0, 0}), unit(2, {kPitch, 0})}, {});
  Trajectory tr;
  tr.positioners = 2;
  for (int k = 0; k < 3; ++k) {
    tr.times.push_back(0.05 * k);
    for (size_t i = 0; i < 2; ++i) {
      tr.alpha.push_back(k == 1 && i == 0 ? 1.5e9 * std::numbers::pi / 180 : s.start[i].alpha);
      tr.beta.push_back(s.start[i].beta);
    }
  }
  const CheckResult c = check_trajectory(s, tr);
  EXPECT_FALSE(c.ok());
  bool unverified = false;
  for (const auto& v : c.violations)
    if (v.what.rfind("sweep too large to verify", 0) == 0) unverified = true;
  EXPECT_TRUE(unverified);
}

TEST(SmallScenes, OnlyTheAsynchronousGuardPassesTheAnyTimingCheck) {
  // A field on which the plain guard leaves one pair's step clear only when both move together.
  const Scene s = testing::hex_scene(37, 1);
  PlannerParams params;
  params.reverse = false;
  const PlanResult plain = plan(make_problem(s, params));
  EXPECT_TRUE(check_trajectory(s, plain.trajectory).ok());
  const CheckResult skewed = check_trajectory(s, plain.trajectory, 1, true);
  EXPECT_FALSE(skewed.timing_collisions.empty()) << "pick a field where the plain guard is tight";
  EXPECT_TRUE(skewed.collisions.empty());
  for (const auto& c : skewed.timing_collisions) EXPECT_LT(c.clearance_mm, 0.02);
  params.async_guard = true;
  const PlanResult async = plan(make_problem(s, params));
  const CheckResult c = check_trajectory(s, async.trajectory, 2, true);
  EXPECT_TRUE(c.ok()) << c.timing_collisions.size() << " steps not apart";
}

TEST(SmallScenes, TwoPositionersSwapSidesWithoutContact) {
  // Each fiber crosses the midline between the bases to the other positioner's side.
  const Scene s = scene_of({unit(1, {0, 0}), unit(2, {kPitch, 0})},
                           {target(1, {18, -5}), target(2, {7.2587, 5})});
  const Problem p = make_problem(s, PlannerParams{});
  const PlanResult r = plan(p);
  EXPECT_EQ(r.outcome[0], Outcome::kConverged);
  EXPECT_EQ(r.outcome[1], Outcome::kConverged);
  EXPECT_GT(fiber_position(s.arms[0], r.trajectory.pose(r.trajectory.samples() - 1, 0)).x(),
            kPitch / 2);
  EXPECT_LT(fiber_position(s.arms[1], r.trajectory.pose(r.trajectory.samples() - 1, 1)).x(),
            kPitch / 2);
  const CheckResult c = check_trajectory(s, r.trajectory);
  EXPECT_TRUE(c.ok());
  EXPECT_GT(c.min_clearance_mm[0], 0.0);
  EXPECT_LE(r.makespan_s, 2 * p.lower_bound_s);
}

TEST(SmallScenes, WithoutRepulsionTheSameSwapStallsAtTheGuard) {
  // The guard alone keeps the pair safe but cannot resolve it: the potential does the work.
  const Scene s = scene_of({unit(1, {0, 0}), unit(2, {kPitch, 0})},
                           {target(1, {18, -5}), target(2, {7.2587, 5})});
  PlannerParams params;
  params.repulsion_gain = 0;
  params.reverse = false;
  params.finish = false;
  const PlanResult r = plan(make_problem(s, params));
  EXPECT_NE(r.outcome[0] == Outcome::kConverged && r.outcome[1] == Outcome::kConverged, true);
  EXPECT_GT(r.guard_holds, 0);
  EXPECT_TRUE(check_trajectory(s, r.trajectory).ok());
  // The way back, from the targets to the folded starts, needs no potential here: the guard,
  // beta first and a neighbour that makes way resolve it.
  params.reverse = true;
  const PlanResult back = plan(make_problem(s, params));
  EXPECT_EQ(back.outcome[0], Outcome::kConverged);
  EXPECT_EQ(back.outcome[1], Outcome::kConverged);
  EXPECT_TRUE(check_trajectory(s, back.trajectory).ok());
}

TEST(SmallScenes, PaperFigure5NearlyArrivedPositionerBacksAwayThenReturns) {
  // Positioner 5 starts 1.3 mm from its target, in the way of positioner 2 (paper Fig. 5).
  const Scene s =
      scene_of({unit(2, {0, 0}), unit(5, {kPitch, 0}, JointPose{127.441 * kDeg, 88.867 * kDeg})},
               {target(2, {19, 4}), target(5, {7, -5}, Parity::kR)});
  const PlanResult r = plan(make_problem(s, PlannerParams{}));
  const Trajectory& tr = r.trajectory;
  const double start_error = fiber_error(s, tr, 0, 1);
  EXPECT_LT(start_error, 2.0);
  double worst = 0;
  size_t worst_at = 0;
  for (size_t k = 0; k < tr.samples(); ++k)
    if (fiber_error(s, tr, k, 1) > worst) worst = fiber_error(s, tr, k, 1), worst_at = k;
  EXPECT_GT(worst, start_error + 5.0) << "positioner 5 should back away by several millimetres";
  EXPECT_LT(worst_at, tr.samples() - 1);
  EXPECT_EQ(r.outcome[1], Outcome::kConverged) << "and come back";
  EXPECT_EQ(r.outcome[0], Outcome::kConverged) << "once positioner 2 has passed";
  EXPECT_TRUE(check_trajectory(s, tr).ok());
}

TEST(SmallScenes, DisabledPositionersNeverMoveAndAreAvoided) {
  const Scene s = scene_of(
      {unit(1, {0, 0}), unit(2, {kPitch, 0}, std::nullopt, false), unit(3, {2 * kPitch, 0})},
      {target(1, {18, -5}), target(3, {2 * kPitch - 18, 5})});
  const PlanResult r = plan(make_problem(s, PlannerParams{}));
  for (size_t k = 0; k < r.trajectory.samples(); ++k) {
    EXPECT_EQ(r.trajectory.pose(k, 1).alpha, r.trajectory.pose(0, 1).alpha);
    EXPECT_EQ(r.trajectory.pose(k, 1).beta, r.trajectory.pose(0, 1).beta);
  }
  EXPECT_EQ(r.outcome[1], Outcome::kDisabled);
  EXPECT_TRUE(check_trajectory(s, r.trajectory).ok());
}

TEST(SmallScenes, StartPosesThatCollideAreRejected) {
  // Two fully extended arms pointing at each other, fibers 0.3 mm apart.
  const Scene s = scene_of({unit(1, {0, 0}, JointPose{0, 30 * kDeg}),
                            unit(2, {46, 0}, JointPose{180 * kDeg, 330 * kDeg})},
                           {});
  try {
    make_problem(s, PlannerParams{});
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.code(), ExitCode::kInvalidScene);
    EXPECT_NE(std::string(e.what()).find("positioners 1 and 2 already collide"), std::string::npos)
        << e.what();
  }
}

TEST(SmallScenes, AUnitWithoutATargetInTheWayOfOneIsParkedClearOfEveryGoal) {
  // Unit 2 has no target and stands, folded at its start, where unit 1's target pose reaches:
  // on its own fiber. Unit 1 is the neighbour on that side, unit 3 the one on the other.
  const Scene alone = scene_of({unit(2, {0, 0})}, {});
  const Vec2 on_2 = fiber_position(alone.arms[0], alone.start[0]);
  const Vec2 side = on_2.normalized() * kPitch;
  const Scene s = scene_of({unit(1, side), unit(2, {0, 0}), unit(3, -side)},
                           {target(1, on_2), target(3, -side - 15 * side.normalized())});
  const Problem p = make_problem(s, PlannerParams{});
  ASSERT_EQ(p.kind[0], GoalKind::kTarget);
  ASSERT_LT(pose_clearance(s, 0, p.goal[0], 1, s.start[1]), 0.0) << "the test's premise";
  // It is given a place clear of both neighbours' goals, and goes there as to a target.
  EXPECT_TRUE(p.parked[1]);
  EXPECT_EQ(p.kind[1], GoalKind::kTarget);
  EXPECT_FALSE(p.targeted(1));
  EXPECT_TRUE(p.targeted(0));
  EXPECT_FALSE(p.parked[0] || p.parked[2]);
  for (size_t j : {0u, 2u})
    EXPECT_GE(pose_clearance(s, 1, p.goal[1], j, p.goal[j]), p.params.guard_clearance_mm);
  const PlanResult r = plan(p);
  EXPECT_EQ(r.outcome[0], Outcome::kConverged);
  EXPECT_EQ(r.outcome[2], Outcome::kConverged);
  EXPECT_EQ(r.outcome[1], Outcome::kHeld);  // no fiber of its own to bring home
  EXPECT_EQ(r.trajectory.pose(r.trajectory.samples() - 1, 1), p.goal[1]);
  EXPECT_TRUE(r.deadlocks.empty());
  EXPECT_TRUE(check_trajectory(s, r.trajectory).ok());
}

TEST(SmallScenes, TargetsWhoseFinalPosesOverlapInEveryAllowedParityAreReportedInfeasible) {
  // Fibers 4.1 mm apart between the bases; with parities R and L the final poses overlap.
  const Scene s =
      scene_of({unit(1, {0, 0}), unit(2, {kPitch, 0})},
               {target(1, {12.6, -2.05}, Parity::kR), target(2, {12.6, 2.05}, Parity::kL)});
  const Problem p = make_problem(s, PlannerParams{});
  int infeasible = 0;
  for (size_t i = 0; i < 2; ++i) infeasible += p.kind[i] == GoalKind::kInfeasible;
  ASSERT_EQ(infeasible, 1);
  const size_t loser = p.kind[0] == GoalKind::kInfeasible ? 0 : 1;
  EXPECT_EQ(p.blocked_by[loser], s.layout.positioners[1 - loser].id);
  const PlanResult r = plan(p);
  EXPECT_EQ(r.outcome[loser], Outcome::kInfeasible);
  EXPECT_EQ(r.outcome[1 - loser], Outcome::kConverged);
  EXPECT_TRUE(check_trajectory(s, r.trajectory).ok());
}

TEST(SmallScenes, OpenParitiesAreChosenJointlySoThatFinalPosesClear) {
  // The same targets with the parities left open: only R with R clears (by 0.1 mm), and the
  // faster-parity default alone would not find it for both.
  const Scene s = scene_of({unit(1, {0, 0}), unit(2, {kPitch, 0})},
                           {target(1, {12.6, -2.05}), target(2, {12.6, 2.05})});
  const Problem p = make_problem(s, PlannerParams{});
  ASSERT_EQ(p.kind[0], GoalKind::kTarget);
  ASSERT_EQ(p.kind[1], GoalKind::kTarget);
  EXPECT_EQ(parity_of(p.goal[0].beta), Parity::kR);
  EXPECT_EQ(parity_of(p.goal[1].beta), Parity::kR);
  const PlanResult r = plan(p);
  EXPECT_TRUE(check_trajectory(s, r.trajectory).ok());
}

TEST(SmallScenes, EveryTrajectoryRespectsSpeedLimitsAndHardStops) {
  const Scene s = scene_of(
      {unit(1, {0, 0}), unit(2, {kPitch, 0}), unit(3, {kPitch / 2, kPitch * std::sqrt(3.0) / 2})},
      {target(1, {-20, 3}), target(2, {kPitch + 15, -15}), target(3, {kPitch / 2, 40})});
  const PlanResult r = plan(make_problem(s, PlannerParams{}));
  const CheckResult c = check_trajectory(s, r.trajectory);
  EXPECT_TRUE(c.violations.empty());
  EXPECT_TRUE(c.collisions.empty());
  EXPECT_EQ(c.converged, 3);
  EXPECT_EQ(r.stop_reason, "converged");
}

}  // namespace
}  // namespace fibertwin

namespace fibertwin {
namespace {

double pair_clearance(const Scene& s, const JointPose& a, const JointPose& b) {
  double c = 1e300;
  for (const EnvelopeLayer& layer : s.model.layers)
    c = std::min(c, capsule_clearance(layer_capsule(s.arms[0], layer, a),
                                      layer_capsule(s.arms[1], layer, b)));
  return c;
}

TEST(SmallScenes, AFoldedNeighbourInTheWayStepsAsideByTheSmallestTurn) {
  // Unit 2 sits folded with its fiber holder towards unit 1, whose arm is out towards it.
  const Scene s = scene_of({unit(1, {0, 0}), unit(2, {kPitch, 0})}, {});
  const Problem p = make_problem(s, PlannerParams{});
  const JointPose folded{0, std::numbers::pi};
  JointPose stuck{0, 0};
  for (double beta = 359; beta >= 200; beta -= 0.25) {  // swung up from the touching extension
    stuck = {quantize_angle(0.0), quantize_angle(beta * kDeg)};
    const double c = pair_clearance(s, stuck, folded);
    if (c > 0.05 && c < 1.0) break;
  }
  const double before = pair_clearance(s, stuck, folded);
  ASSERT_GT(before, 0.05);
  ASSERT_LT(before, 1.0);
  const std::vector<JointPose> poses{stuck, folded};
  const auto aside = make_way_pose(p, 1, 0, stuck, poses);
  ASSERT_TRUE(aside);
  EXPECT_GE(pair_clearance(s, stuck, *aside), before + 1.0);
  EXPECT_LE(std::abs(aside->alpha - folded.alpha), 90 * kDeg + 1e-9);
  EXPECT_GE(aside->beta, s.arms[1].beta.min);
  // Only a neighbour that may yield is asked.
  EXPECT_EQ(blocker_ahead(p, 0, stuck, poses, {0, 1}), 1);
  EXPECT_EQ(blocker_ahead(p, 0, stuck, poses, {0, 0}), -1);
}

}  // namespace
}  // namespace fibertwin
