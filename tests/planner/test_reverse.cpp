// The reverse strategy: the way back from the targets, played backwards (planner/plan.cpp).
#include <gtest/gtest.h>

#include "models/units.h"
#include "planner/check.h"
#include "planner/internal/descent.h"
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

TEST(Reverse, ArrivalStallEndsADescentOnceNoMoreArriveAndOnlyCutsIt) {
  // The forward descent of hex 61 seed 1 leaves some short, creeping until the cap. With
  // arrival_stall_s it stops that long after the most arrived, and is the same descent up to there.
  const Scene s = testing::hex_scene(61, 1);
  PlannerParams params;
  params.reverse = false;
  params.stall_time_s = 100;
  const Problem open_ended = make_problem(s, params);
  params.arrival_stall_s = 1.0;
  const Problem cut = make_problem(s, params);
  std::vector<JointPose> start;
  for (const JointPose& q : s.start)
    start.push_back({quantize_angle(q.alpha), quantize_angle(q.beta)});
  const long cap = 800;
  const Descent a = descend(open_ended, start, cap), b = descend(cut, start, cap);
  ASSERT_FALSE(a.all_home);
  EXPECT_EQ(b.stop_reason, "stalled");
  ASSERT_LT(b.steps, a.steps);
  const size_t n = s.arms.size();
  int most = -1;
  long when = 0;
  for (size_t k = 0; k < b.trajectory.samples(); ++k) {
    int home = 0;
    for (size_t i = 0; i < n; ++i) home += cut.movable(i) && b.trajectory.pose(k, i) == cut.goal[i];
    if (home > most) most = home, when = static_cast<long>(k);
    for (size_t i = 0; i < n; ++i) EXPECT_EQ(b.trajectory.pose(k, i), a.trajectory.pose(k, i));
  }
  EXPECT_EQ(b.steps - when, 20);  // 1 s at 0.05 s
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
