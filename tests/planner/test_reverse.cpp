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
  params.finish = false;  // the descents alone (test_finish.cpp tests the finishing searches)
  params.compact = false;
  params.threads = threads;
  params.async_guard = async;
  return plan(make_problem(s, params));
}

TEST(Reverse, OnAHundredSmallFieldsLeavesAFifthOfWhatForwardLeavesShort) {
  // Measured (docs/performance.md, "Small fields"): 19 positioners, seeds 1-400, forward 410
  // left short, the way back 38; seeds 1-100 here.
  size_t forward = 0, reverse = 0;
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    const Scene s = testing::hex_scene(19, seed);
    forward += plan_with(s, Strategy::kForward).deadlocks.size();
    const PlanResult r = plan_with(s, Strategy::kReverse);
    reverse += r.deadlocks.size();
    EXPECT_TRUE(check_trajectory(s, r.trajectory).ok()) << "seed " << seed;
  }
  EXPECT_GT(forward, 0u);
  EXPECT_LE(5 * reverse, forward) << "reverse " << reverse << ", forward " << forward;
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
