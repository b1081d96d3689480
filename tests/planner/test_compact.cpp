// Compaction (planner/internal/compact.h): those that start late start earlier together, the few
// that start early are planned again; the move ends sooner, everyone where they were, and the
// checker finds no collision.
#include <gtest/gtest.h>

#include "planner/check.h"
#include "planner/planner.h"
#include "scenes/scene.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

PlanResult plan_with(const Scene& s, bool compact, bool async = false) {
  PlannerParams params;
  params.compact = compact;
  params.async_guard = async;
  return plan(make_problem(s, params));
}

int converged(const PlanResult& r) {
  int c = 0;
  for (Outcome o : r.outcome) c += o == Outcome::kConverged;
  return c;
}

void expect_same_ends(const PlanResult& a, const PlanResult& b, const std::string& name) {
  const size_t n = a.trajectory.positioners, la = a.trajectory.samples() - 1,
               lb = b.trajectory.samples() - 1;
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(a.trajectory.pose(la, i).alpha, b.trajectory.pose(lb, i).alpha) << name << " " << i;
    EXPECT_EQ(a.trajectory.pose(la, i).beta, b.trajectory.pose(lb, i).beta) << name << " " << i;
  }
}

TEST(Compact, EndsSoonerWithEveryoneWhereTheyWereAndNoCollision) {
  // Measured: hex 61 seed 5 ends 8.65 s sooner, seeds 1, 2 and 4 by 1-4 s.
  int shorter = 0;
  for (uint64_t seed : {1, 2, 4, 5}) {
    const std::string name = "hex 61 seed " + std::to_string(seed);
    const Scene s = testing::hex_scene(61, seed);
    const PlanResult as_planned = plan_with(s, false);
    const PlanResult r = plan_with(s, true);
    EXPECT_LE(r.makespan_s, as_planned.makespan_s) << name;
    EXPECT_NEAR(r.compacted_s, as_planned.makespan_s - r.makespan_s, 1e-9) << name;
    shorter += r.makespan_s < as_planned.makespan_s;
    EXPECT_EQ(converged(r), converged(as_planned)) << name;
    expect_same_ends(r, as_planned, name);
    const CheckResult c = check_trajectory(s, r.trajectory);
    EXPECT_TRUE(c.ok()) << name << ": " << c.collisions.size() << " collisions, "
                        << c.violations.size() << " violations";
    EXPECT_EQ(c.converged, converged(r)) << name;
  }
  EXPECT_EQ(shorter, 4);
}

TEST(Compact, KeepsTheAsynchronousGuard) {
  const Scene s = testing::hex_scene(61, 5);
  const PlanResult r = plan_with(s, true, true);
  EXPECT_GT(r.compacted_s, 0);
  const CheckResult c = check_trajectory(s, r.trajectory, 1, true);
  EXPECT_TRUE(c.ok());
  EXPECT_TRUE(c.timing_collisions.empty()) << c.timing_collisions.size() << " pairs";
}

TEST(Compact, SameTrajectoryForAnyThreadCount) {
  const Scene s = testing::hex_scene(61, 5);
  PlannerParams one, two;
  two.threads = 2;
  const PlanResult a = plan(make_problem(s, one)), b = plan(make_problem(s, two));
  EXPECT_GT(a.compacted_s, 0);
  EXPECT_EQ(a.trajectory.alpha, b.trajectory.alpha);
  EXPECT_EQ(a.trajectory.beta, b.trajectory.beta);
}

}  // namespace
}  // namespace fibertwin
