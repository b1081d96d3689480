// The driver's move (issue 12 item 1): plan --drive keeps every motor rule by construction, stays
// collision free by its guard, lands where the plan ends, and the landing table it relies on is
// exact.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <utility>

#include <gtest/gtest.h>

#include "models/drive.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/drive.h"
#include "planner/internal/landing.h"
#include "planner/planner.h"
#include "scenes/waveform.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

// Whether some sequence of segments moves exactly `d` steps from speed v (towards the goal) and
// ends at rest: a search over every sequence (memoised on speed and distance).
bool lands_by_search(const JointDrive& j, int v, long d,
                     std::map<std::pair<int, long>, bool>& memo) {
  if (d == 0 && v <= j.change) return true;
  const auto key = std::make_pair(v, d);
  if (const auto it = memo.find(key); it != memo.end()) return it->second;
  bool found = false;
  for (int s = std::max(j.lo, v - j.change); s <= std::min(j.hi, v + j.change) && !found; ++s)
    found = s <= d && lands_by_search(j, s, d - s, memo);
  return memo[key] = found;
}

TEST(Drive, TheLandingTableIsExactOnSmallRules) {
  for (const JointDrive j :
       {JointDrive{1, 3, 10, 4}, JointDrive{1, 2, 9, 2}, JointDrive{1, 4, 7, 5}}) {
    const LandingTable table(j);
    std::map<std::pair<int, long>, bool> memo;
    for (int v = 0; v <= j.hi; ++v)
      for (long d = 0; d <= 45; ++d)
        EXPECT_EQ(table.can_land(v, d), lands_by_search(j, v, d, memo))
            << "lo " << j.lo << " hi " << j.hi << " change " << j.change << ": v " << v << " d "
            << d;
  }
}

TEST(Drive, BrakingKeepsTheRules) {
  const JointDrive j = joint_drive(load_model("moons"), 0);
  EXPECT_EQ(j.lo, 66);  // 4.38 deg/s at 120 steps per degree, 0.125 s
  EXPECT_EQ(j.hi, 250);
  EXPECT_EQ(j.change, 100);
  EXPECT_EQ(brake_step(j, 250), 150);
  EXPECT_EQ(brake_step(j, 150), 66);
  EXPECT_EQ(brake_step(j, -150), -66);
  EXPECT_EQ(brake_step(j, 66), 0);
  EXPECT_EQ(brake_distance(j, 250), 150 + 66);
}

// The plan of a small MOONS field, and its driver's move.
struct Driven {
  Scene scene;
  PlanResult planned;
  DriveResult drive;
};
Driven drive_field(int n, uint64_t seed, int threads = 1) {
  Driven d{testing::hex_scene(n, seed), {}, {}};
  PlannerParams params;
  params.threads = threads;
  d.planned = plan(make_problem(d.scene, params));
  d.drive = drive_plan(d.scene, d.planned.trajectory, params);
  return d;
}

TEST(Drive, TheDriversMoveKeepsEveryRuleAndLandsWhereThePlanEnds) {
  for (uint64_t seed : {1, 2}) {
    const Driven d = drive_field(19, seed);
    const Trajectory& tr = d.drive.trajectory;
    EXPECT_EQ(d.drive.landed, 19) << "seed " << seed;
    const CheckResult c = check_trajectory(d.scene, tr);
    EXPECT_TRUE(c.ok()) << "seed " << seed << ": " << c.collisions.size() << " collisions, "
                        << c.violations.size() << " violations";
    int planned = 0;
    for (Outcome o : d.planned.outcome) planned += o == Outcome::kConverged;
    EXPECT_EQ(c.converged, planned) << "seed " << seed;
    const WaveformConversion w = waveform_from_trajectory(d.scene, tr);
    EXPECT_TRUE(w.violations.empty()) << "seed " << seed;
    const std::vector<WaveformViolation> v = waveform_violations(d.scene.model, w.waveform);
    EXPECT_TRUE(v.empty()) << "seed " << seed << ": " << (v.empty() ? "" : v[0].message());
    // Replayed from its steps, the waveform is the trajectory, sample for sample.
    const Trajectory replay = waveform_trajectory(w.waveform, d.scene.layout, "test");
    EXPECT_EQ(replay.times, tr.times);
    EXPECT_EQ(replay.alpha, tr.alpha);
    EXPECT_EQ(replay.beta, tr.beta);
    // The plan itself breaks the rules (full speed from rest in one 0.05 s sample).
    EXPECT_FALSE(waveform_from_trajectory(d.scene, d.planned.trajectory).violations.empty());
  }
}

TEST(Drive, TheSameMoveOnAnyThreadCount) {
  const Driven one = drive_field(37, 3, 1), two = drive_field(37, 3, 2);
  EXPECT_EQ(one.drive.trajectory.alpha, two.drive.trajectory.alpha);
  EXPECT_EQ(one.drive.trajectory.beta, two.drive.trajectory.beta);
  EXPECT_EQ(one.drive.guard_stops, two.drive.guard_stops);
}

TEST(Drive, AModelWithoutRulesIsRefused) {
  Driven d{testing::hex_scene(7, 1), {}, {}};
  d.scene.model.drive.reset();
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      drive_plan(d.scene, Trajectory{{0}, 7, std::vector<double>(7), std::vector<double>(7)},
                 PlannerParams{}),
      InputError, "has no drive rule set");
}

}  // namespace
}  // namespace fibertwin
