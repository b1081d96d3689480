// Compaction (planner/internal/compact.h): those that start late start earlier, each by a shift of
// its own, the few no shift fits are planned again; the move ends sooner, everyone where they
// were, and the checker finds no collision.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>

#include "models/units.h"
#include "planner/check.h"
#include "planner/internal/compact.h"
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

// The folded start of `s` held for samples 0 to `last`, but for alpha turns: `turns(i, k)` steps
// of `turn_deg` each for positioner i at sample k.
Trajectory alpha_turns(const Scene& s, const Problem& p, long last, double turn_deg,
                       const std::function<long(size_t, long)>& turns) {
  Trajectory tr;
  tr.positioners = s.arms.size();
  for (long k = 0; k <= last; ++k) {
    tr.times.push_back(static_cast<double>(k) * p.params.dt_s);
    for (size_t i = 0; i < tr.positioners; ++i) {
      const double alpha = quantize_angle(s.start[i].alpha) +
                           turn_deg * kRadPerDeg * static_cast<double>(turns(i, k));
      tr.alpha.push_back(quantize_angle(alpha));
      tr.beta.push_back(quantize_angle(s.start[i].beta));
    }
  }
  return tr;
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

TEST(Compact, ASecondClimbOnTheShortenedMoveShortensItAgain) {
  // Measured: hex 61 seed 1, 12.60 s after one climb of the ladder, 10.50 s after the climbs.
  const Scene s = testing::hex_scene(61, 1);
  PlannerParams once, climbs;
  once.compact_passes = 1;
  const PlanResult a = plan(make_problem(s, once)), b = plan(make_problem(s, climbs));
  EXPECT_GT(a.compacted_s, 0);
  EXPECT_LT(b.makespan_s, a.makespan_s);
  EXPECT_EQ(converged(b), converged(a));
  expect_same_ends(a, b, "hex 61 seed 1");
  const CheckResult c = check_trajectory(s, b.trajectory);
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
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

TEST(Compact, AnEarlyMoverKeepsItsMovesWithItsWaitShortened) {
  // Positioner 1 turns its alpha at the fold early, waits, and turns again at the end (as after
  // leg 0 of the way back); positioner 2 turns only at the end; both folded, so nothing can
  // touch. Shifted 100 samples earlier, 2 moves as before; 1 keeps both of its turns, the first
  // at its own time and the last as timed as 2's, the wait between them 100 samples shorter.
  const Scene s = testing::hex_scene(7, 1);
  const Problem p = make_problem(s, PlannerParams{});
  const long bound = static_cast<long>(std::ceil(p.lower_bound_s / p.params.dt_s - 1e-9));
  const long last = bound + 100;
  ASSERT_GT(bound, 40);
  const Trajectory tr = alpha_turns(s, p, last, 0.1, [&](size_t i, long k) {
    if (i == 1) return std::min(k, 10L) + std::max(0L, k - (last - 20));
    return i == 2 ? std::max(0L, k - (last - 30)) : 0L;
  });
  Trajectory out = tr;
  ASSERT_EQ(compact(p, out), 100);
  ASSERT_EQ(out.samples(), static_cast<size_t>(last - 100 + 1));
  for (size_t k = 0; k < out.samples(); ++k) {
    EXPECT_EQ(out.pose(k, 2), tr.pose(k + 100, 2)) << k;
    const size_t was = k <= 10 ? k : std::max(10, static_cast<int>(k) + 100);
    EXPECT_EQ(out.pose(k, 1), tr.pose(was, 1)) << k;
  }
  EXPECT_TRUE(check_trajectory(s, out).ok());
}

TEST(Compact, AnEarlyMoverIsShiftedAsFarAsItsStartAllowsAndKeepsItsMove) {
  // Positioner 1 starts turning its alpha at sample 60 and turns slowly until 50 samples before
  // the end, without a wait; positioner 2 turns only at the end; both folded, so nothing can touch.
  // The move 100 samples shorter: 2 shifted by 100, 1 by the 60 its start allows, which is enough
  // for it to end in time, so it keeps its move, pose for pose (the common shift alone planned it
  // again, by a search).
  const Scene s = testing::hex_scene(7, 1);
  const Problem p = make_problem(s, PlannerParams{});
  const long bound = static_cast<long>(std::ceil(p.lower_bound_s / p.params.dt_s - 1e-9));
  const long last = bound + 100;
  ASSERT_GT(bound, 40);
  const Trajectory tr = alpha_turns(s, p, last, 0.05, [&](size_t i, long k) {
    if (i == 1) return std::clamp(k - 60, 0L, last - 110);
    return i == 2 ? std::max(0L, k - (last - 30)) : 0L;
  });
  Trajectory out = tr;
  ASSERT_EQ(compact(p, out), 100);
  ASSERT_EQ(out.samples(), static_cast<size_t>(last - 100 + 1));
  const size_t end = static_cast<size_t>(last);
  for (size_t k = 0; k < out.samples(); ++k) {
    EXPECT_EQ(out.pose(k, 2), tr.pose(k + 100, 2)) << k;
    EXPECT_EQ(out.pose(k, 1), tr.pose(std::min(k + 60, end), 1)) << k;
  }
  EXPECT_TRUE(check_trajectory(s, out).ok());
}

}  // namespace
}  // namespace fibertwin
