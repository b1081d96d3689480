// The reverse strategy: the way back from the targets, played backwards (planner/plan.cpp).
#include <filesystem>

#include <gtest/gtest.h>

#include "planner/check.h"
#include "planner/planner.h"
#include "scenes/scene.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

enum class Strategy { kForward, kReverse };

int converged(const PlanResult& r) {
  int c = 0;
  for (Outcome o : r.outcome) c += o == Outcome::kConverged;
  return c;
}

PlanResult plan_with(const Scene& s, Strategy strategy, int threads = 1, bool async = false) {
  PlannerParams params;
  params.reverse = strategy == Strategy::kReverse;
  params.threads = threads;
  params.async_guard = async;
  return plan(make_problem(s, params));
}

TEST(Reverse, ReachesMoreTargetsThanForwardAndStaysCollisionFree) {
  int forward = 0, reverse = 0;
  for (uint64_t seed : {1, 2, 3}) {
    const Scene s = testing::hex_scene(169, seed);
    const PlanResult f = plan_with(s, Strategy::kForward);
    const PlanResult r = plan_with(s, Strategy::kReverse);
    forward += converged(f);
    reverse += converged(r);
    const CheckResult c = check_trajectory(s, r.trajectory);
    EXPECT_TRUE(c.ok()) << "seed " << seed << ": " << c.collisions.size() << " collisions, "
                        << c.violations.size() << " violations";
    const Problem p = make_problem(s, PlannerParams{});
    EXPECT_LE(r.makespan_s, std::max(2 * p.lower_bound_s, p.lower_bound_s + 10) + 1e-9);
    EXPECT_GE(r.reverse_rounds, 1);
  }
  EXPECT_GT(reverse, forward);
}

TEST(Reverse, SameTrajectoryForAnyThreadCount) {
  const Scene s = testing::hex_scene(61, 4);
  const PlanResult one = plan_with(s, Strategy::kReverse, 1);
  const PlanResult two = plan_with(s, Strategy::kReverse, 2);
  EXPECT_EQ(one.trajectory.times, two.trajectory.times);
  EXPECT_EQ(one.trajectory.alpha, two.trajectory.alpha);
  EXPECT_EQ(one.trajectory.beta, two.trajectory.beta);
}

TEST(Reverse, AsynchronousGuardHoldsWhenPlayedBackwards) {
  // swept_apart is symmetric in time, so the reversed leg keeps every step safe for any timing.
  const Scene s = testing::hex_scene(37, 1);
  const PlanResult r = plan_with(s, Strategy::kReverse, 1, true);
  const CheckResult c = check_trajectory(s, r.trajectory, 1, true);
  EXPECT_TRUE(c.ok()) << c.timing_collisions.size() << " steps not apart, " << c.collisions.size()
                      << " collisions";
}

TEST(Reverse, MoonsSoftwareTestCasesReachMoreThanForward) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  // The deadlock cases of VLT-TRE-MON-14620-3010, 2 and 19 positioners.
  const std::string dir = testing::shared_data(
      "moons/from_Stefano/VLT-TRE-MON-14620-3010 Fibre Positioner Software Test Cases/");
  int forward_complete = 0, reverse_complete = 0, cases = 0;
  for (int n : {2, 19})
    for (int k = 1; k <= (n == 2 ? 15 : 10); ++k) {
      const std::string targets =
          dir + "targets_" + std::to_string(n) + "fp_case_" + std::to_string(k) + ".txt";
      if (!std::filesystem::exists(targets)) continue;
      const Model model = load_model("moons");
      const Layout layout =
          read_any_layout(dir + "config_" + std::to_string(n) + "fp_cases.cfg", model);
      const Scene s = make_scene(model, layout, read_any_targets(targets, layout), targets);
      const Problem p = make_problem(s, PlannerParams{});
      int feasible = 0;
      for (GoalKind kind : p.kind) feasible += kind == GoalKind::kTarget;
      const PlanResult f = plan_with(s, Strategy::kForward), r = plan_with(s, Strategy::kReverse);
      forward_complete += converged(f) == feasible;
      reverse_complete += converged(r) == feasible;
      EXPECT_TRUE(check_trajectory(s, r.trajectory).ok()) << targets;
      ++cases;
    }
  ASSERT_GT(cases, 0);
  EXPECT_GT(reverse_complete, forward_complete);
}

}  // namespace
}  // namespace fibertwin
