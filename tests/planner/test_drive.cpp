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
#include "models/kinematics.h"
#include "planner/check.h"
#include "planner/drive.h"
#include "planner/internal/guard.h"
#include "planner/internal/landing.h"
#include "planner/internal/leg_groups.h"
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

// A MOONS scene of `units` whose targets are their fibers at `at` (one pose per unit).
Scene scene_targeting(const std::vector<LayoutEntry>& units, const std::vector<JointPose>& at) {
  const Scene bare = testing::moons_scene(units);
  std::vector<Target> targets;
  for (size_t i = 0; i < units.size(); ++i)
    targets.push_back(testing::target(units[i].id, fiber_position(bare.arms[i], at[i])));
  return testing::moons_scene(units, targets);
}

// Two MOONS units where random field 26's drive left them (hex 1051 units 31 and 43): unit 31 at
// rest 40 beta steps short of its goal, fewer than a segment's least (66), so it cannot land
// straight; stepping back meets unit 43, which holds beside it. With `far_moving`, a third unit
// far from both turns its alpha arm for 6 s, so the plane is not at rest; without, it holds.
DriveResult drive_beside_a_held_neighbour(bool far_moving, Scene& scene, JointPose& goal) {
  const double deg = std::acos(-1.0) / 180;
  const JointPose start{6.075 * deg, 240.1425 * deg};
  goal = JointPose{6.073869 * deg, 240.587675 * deg};
  const JointPose held{106.675001 * deg, 68.287501 * deg};
  const JointPose far_start{90 * deg, 180 * deg};
  const JointPose far_goal = far_moving ? JointPose{180 * deg, 180 * deg} : far_start;
  scene = scene_targeting({testing::layout_entry(31, Vec2(63.14675, -21.874676), start),
                           testing::layout_entry(43, Vec2(75.7761, -43.749352), held),
                           testing::layout_entry(1, Vec2(0, 0))},
                          {goal, held, far_goal});
  // The plan: unit 31 goes in over a second, unit 43 holds; it ends then, or with the far unit.
  Trajectory plan;
  plan.positioners = 3;
  for (int k = 0; k <= (far_moving ? 120 : 20); ++k) {
    const double f = std::min(1.0, k / 20.0), g = k / 120.0;
    plan.times.push_back(0.05 * k);
    plan.alpha.insert(plan.alpha.end(), {start.alpha + f * (goal.alpha - start.alpha), held.alpha,
                                         far_start.alpha + g * (far_goal.alpha - far_start.alpha)});
    plan.beta.insert(plan.beta.end(),
                     {start.beta + f * (goal.beta - start.beta), held.beta, far_start.beta});
  }
  return drive_plan(scene, plan, PlannerParams{});
}

void expect_lands_beside_a_held_neighbour(bool far_moving) {
  Scene scene;
  JointPose goal;
  const DriveResult d = drive_beside_a_held_neighbour(far_moving, scene, goal);
  EXPECT_TRUE(d.short_ids.empty()) << "short: unit " << d.short_ids[0];
  EXPECT_EQ(d.landed, 3);
  const CheckResult c = check_trajectory(scene, d.trajectory);
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
  EXPECT_EQ(c.converged, 3);
  // It went past its goal on the way, by more than half a degree.
  double most = 0;
  for (size_t k = 0; k < d.trajectory.samples(); ++k)
    most = std::max(most, d.trajectory.pose(k, 0).beta);
  EXPECT_GT(most, goal.beta + 0.5 * std::acos(-1.0) / 180);
  EXPECT_TRUE(waveform_from_trajectory(scene, d.trajectory).violations.empty());
}

// Going past and landing back from one segment would take unit 31 a first segment of 106 steps,
// more than the 100 a joint may take from rest: it goes past in two and comes back (before, it
// stood there for good).
TEST(Drive, AUnitTooCloseToGoPastInOneSegmentGoesPastInTwo) {
  expect_lands_beside_a_held_neighbour(true);
}

// With the plane otherwise at rest, the leg goes on while a held unit has ways in left to try
// (before, a second at rest ended it after eight of its twelve, and the next leg asked the same).
TEST(Drive, AHeldUnitTriesItsWaysInBeforeTheLegEnds) {
  expect_lands_beside_a_held_neighbour(false);
}

// Random field 47's units 130 and 93 as its drive left them: 93 home (on its motor steps), 130 69
// beta steps short and planned to go in over a second. The plan ended the pair at the guard's
// clearance, and rounded to steps (a fiber moves by up to 0.002 mm) 130's goal breaks it beside
// 93. `tolerance_mm`: the model's positioning tolerance.
struct BesideHome {
  Scene scene;
  Trajectory plan;
  JointPose home, rounded;
  bool clear(const JointPose& a, const JointPose& b) const {
    const Problem guard = make_problem(scene, PlannerParams{});
    const Motion ma{&scene.arms[0], a, a}, mb{&scene.arms[1], b, b};
    return pair_step_clear(guard, ma, arm_frame(scene.arms[0], a), mb, arm_frame(scene.arms[1], b));
  }
};
BesideHome beside_home(double tolerance_mm) {
  const double deg = std::acos(-1.0) / 180;
  const double alpha_step = 2 * std::acos(-1.0) / 43200, beta_step = 2 * std::acos(-1.0) / 32000;
  const JointPose start{90 * deg + 8739 * alpha_step, 180 * deg - 9312 * beta_step};
  const JointPose goal{162.823887 * deg, 76.014331 * deg};
  BesideHome b;
  b.home = JointPose{90 * deg + 10036 * alpha_step, 180 * deg + 4607 * beta_step};
  b.rounded = JointPose{start.alpha,
                        start.beta + std::round((goal.beta - start.beta) / beta_step) * beta_step};
  b.scene = scene_targeting({testing::layout_entry(130, Vec2(12.62935, 153.122731), start),
                             testing::layout_entry(93, Vec2(0, 131.248055), b.home)},
                            {goal, b.home});
  b.scene.model.positioning_tolerance_mm = tolerance_mm;
  b.plan.positioners = 2;
  for (int k = 0; k <= 20; ++k) {
    const double f = k / 20.0;
    b.plan.times.push_back(0.05 * k);
    b.plan.alpha.insert(b.plan.alpha.end(),
                        {start.alpha + f * (goal.alpha - start.alpha), b.home.alpha});
    b.plan.beta.insert(b.plan.beta.end(), {start.beta + f * (goal.beta - start.beta), b.home.beta});
  }
  return b;
}

// 130 lands a step or two off instead, clear of 93 and with its fiber on target, and 93 stays
// home (before, the guard held 130 short, and the leg planned again from there moved 93 aside for
// good: 0.82 mm off).
TEST(Drive, AGoalRoundedToStepsIntoANeighboursClearanceLandsAStepOff) {
  const BesideHome b = beside_home(0.02);
  ASSERT_FALSE(b.clear(b.rounded, b.home));
  const DriveResult d = drive_plan(b.scene, b.plan, PlannerParams{});
  EXPECT_TRUE(d.short_ids.empty()) << "short: unit " << d.short_ids[0];
  const CheckResult c = check_trajectory(b.scene, d.trajectory);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.converged, 2);
  const size_t last = d.trajectory.samples() - 1;
  EXPECT_TRUE(b.clear(d.trajectory.pose(last, 0), b.home));
  EXPECT_NE(d.trajectory.pose(last, 0), b.rounded);
  EXPECT_NEAR(d.trajectory.pose(last, 1).alpha, b.home.alpha, 1e-7);
  EXPECT_NEAR(d.trajectory.pose(last, 1).beta, b.home.beta, 1e-7);
}

// With a tolerance of 1 micron no step off puts 130's fiber on target, so it stays short; the leg
// planned again lands it only by moving 93 off its target for good, and is not kept: the driven
// move ends with 93 home and 130 named short (before, 93 ended 0.82 mm off and no unit was named).
TEST(Drive, ALaterLegThatMovesAFiberOffItsTargetToLandAnotherIsNotKept) {
  const BesideHome b = beside_home(0.001);
  const DriveResult d = drive_plan(b.scene, b.plan, PlannerParams{});
  EXPECT_EQ(d.short_ids, std::vector<int>{130});
  const CheckResult c = check_trajectory(b.scene, d.trajectory);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.converged, 1);
  const size_t last = d.trajectory.samples() - 1;
  EXPECT_NEAR(d.trajectory.pose(last, 1).alpha, b.home.alpha, 1e-7);
  EXPECT_NEAR(d.trajectory.pose(last, 1).beta, b.home.beta, 1e-7);
}

// Three units in a row (0 next to 1, 1 next to 2): 0 moves until sample 10, 1 holds, 2 stops at
// sample 3. `moving` is what the next leg moves, one degree a sample for five samples.
struct Row {
  Trajectory tr, next;
  std::vector<std::vector<size_t>> near{{1}, {0, 2}, {1}};
};
Row row_of_three(size_t moving) {
  Row r;
  r.tr.positioners = r.next.positioners = 3;
  const double deg = std::acos(-1.0) / 180;
  for (long k = 0; k < 12; ++k) {
    r.tr.times.push_back(0.125 * static_cast<double>(k));
    const double d = static_cast<double>(k);
    r.tr.alpha.insert(r.tr.alpha.end(), {std::min(d, 10.0) * deg, 0.0, std::min(d, 3.0) * deg});
    r.tr.beta.insert(r.tr.beta.end(), {0.0, 0.0, 0.0});
  }
  const JointPose end[3] = {r.tr.pose(11, 0), r.tr.pose(11, 1), r.tr.pose(11, 2)};
  for (long k = 0; k < 6; ++k) {
    r.next.times.push_back(0.125 * static_cast<double>(k));
    for (size_t i = 0; i < 3; ++i) {
      r.next.alpha.push_back(end[i].alpha + (i == moving ? static_cast<double>(k) * deg : 0.0));
      r.next.beta.push_back(0.0);
    }
  }
  return r;
}

TEST(Drive, ALaterLegStartsWhereItsNeighboursHaveStoppedNotWhereThePlaneHas) {
  std::vector<uint8_t> placed;
  // Unit 2 and its one neighbour have stopped by sample 3: its leg starts at 4 (after a held
  // segment), while unit 0, which cannot touch it, still moves.
  {
    const Row r = row_of_three(2);
    EXPECT_EQ(group_start(move_ends(r.tr), r.near, {2}), 4);
    const Trajectory j = join_groups(r.tr, r.next, r.near, 256, 0.125, placed);
    EXPECT_EQ(placed, (std::vector<uint8_t>{0, 0, 1}));
    ASSERT_EQ(j.samples(), 11u);  // ends with unit 0's last motion, not after the leg
    for (size_t k = 0; k < j.samples(); ++k) {
      EXPECT_EQ(j.pose(k, 0), r.tr.pose(k, 0)) << k;
      EXPECT_EQ(j.pose(k, 2), k < 4 ? r.tr.pose(k, 2) : r.next.pose(std::min<size_t>(k - 4, 5), 2))
          << k;
      EXPECT_DOUBLE_EQ(j.times[k], 0.125 * static_cast<double>(k));
    }
  }
  // Unit 1 waits for both its neighbours: its leg starts at sample 10, when unit 0 stops.
  {
    const Row r = row_of_three(1);
    const Trajectory j = join_groups(r.tr, r.next, r.near, 256, 0.125, placed);
    EXPECT_EQ(placed, (std::vector<uint8_t>{0, 1, 0}));
    ASSERT_EQ(j.samples(), 16u);
    EXPECT_EQ(j.pose(10, 1), r.tr.pose(11, 1));
    EXPECT_EQ(j.pose(15, 1), r.next.pose(5, 1));
    // Past the driver's last segment it is left out, holding where the leg before left it.
    const Trajectory cut = join_groups(r.tr, r.next, r.near, 14, 0.125, placed);
    EXPECT_EQ(placed, (std::vector<uint8_t>{0, 0, 0}));
    ASSERT_EQ(cut.samples(), 11u);
    for (size_t k = 0; k < cut.samples(); ++k) EXPECT_EQ(cut.pose(k, 1), r.tr.pose(k, 1));
  }
}

// plan --drive's result describes the driven move, sample for sample: its report's convergence
// over time once read past the end of the driven move's times, which is shorter than the plan.
TEST(Drive, TheDrivenResultCountsTheDrivenMovesSamples) {
  for (uint64_t seed : {1, 2}) {
    const Scene scene = testing::hex_scene(19, seed);
    PlannerParams params;
    PlanResult r = plan(make_problem(scene, params));
    const size_t planned = r.trajectory.samples();
    const DriveResult d = drive_in_place(scene, r, params);
    EXPECT_NE(r.trajectory.samples(), planned) << "seed " << seed;
    EXPECT_EQ(r.trajectory.alpha, d.trajectory.alpha);
    EXPECT_EQ(r.converged_count.size(), r.trajectory.samples());
    EXPECT_EQ(r.steps + 1, static_cast<int>(r.trajectory.samples()));
    EXPECT_DOUBLE_EQ(r.makespan_s, r.trajectory.times.back());
    int converged = 0;
    for (Outcome o : r.outcome) converged += o == Outcome::kConverged;
    EXPECT_EQ(r.converged_count.back(), converged) << "seed " << seed;
    // The report's final errors are the driven fibers', not the plan's.
    const size_t last = r.trajectory.samples() - 1;
    for (size_t i = 0; i < scene.arms.size(); ++i) {
      if (scene.target_of[i] < 0) continue;
      const Vec2 target = scene.targets.targets[static_cast<size_t>(scene.target_of[i])].position;
      EXPECT_DOUBLE_EQ(r.final_error_mm[i],
                       (fiber_position(scene.arms[i], r.trajectory.pose(last, i)) - target).norm())
          << "seed " << seed << " unit " << i;
    }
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
