// The reverse strategy: the way back from the targets, played backwards (planner/plan.cpp).
#include <gtest/gtest.h>

#include "planner/check.h"
#include "planner/planner.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

enum class Strategy { kForward, kReverse };

PlanResult plan_with(const Scene& s, Strategy strategy, int threads = 1, bool async = false) {
  PlannerParams params;
  params.reverse = strategy == Strategy::kReverse;
  params.threads = threads;
  params.async_guard = async;
  return plan(make_problem(s, params));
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

}  // namespace
}  // namespace fibertwin
