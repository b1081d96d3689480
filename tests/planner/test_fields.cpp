// Full MOONS focal planes: zero collisions by the independent swept check, and the output does
// not depend on the number of threads.
#include <utility>

#include <gtest/gtest.h>

#include "models/bodies.h"
#include "planner/check.h"
#include "planner/drive.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "scenes/trajectory.h"
#include "scenes/waveform.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

Scene random_moons_field(int n, uint64_t seed, bool open_parities = false) {
  const Model model = load_model("moons");
  const Layout layout = hex_layout(n, model.pitch_mm);
  FieldOptions o;
  o.seed = seed;
  o.open_parities = open_parities;
  return make_scene(model, layout, random_field(model, layout, o), "random");
}

// Plans, checks, and returns the converged share of the targets.
double plan_and_check(const Scene& scene, int threads = 2) {
  PlannerParams params;
  params.threads = threads;
  const Problem problem = make_problem(scene, params);
  const PlanResult r = plan(problem);
  const CheckResult c = check_trajectory(scene, r.trajectory, threads);
  EXPECT_TRUE(c.collisions.empty()) << scene.name << ": " << c.collisions.size() << " collisions";
  EXPECT_TRUE(c.violations.empty()) << scene.name << ": " << c.violations.size() << " violations";
  EXPECT_GT(c.min_clearance_mm[0], 0.0);
  EXPECT_GT(c.min_clearance_mm[1], 0.0);
  // The descents end by 2 lower bounds; the finishing searches may extend the move to its cap.
  EXPECT_LE(r.makespan_s, params.finish_time_factor * problem.lower_bound_s + 1e-9) << scene.name;
  int converged = 0;
  for (Outcome o : r.outcome) converged += o == Outcome::kConverged;
  EXPECT_EQ(converged, c.converged);  // the planner and the checker agree on who arrived
  return static_cast<double>(c.converged) / c.targets;
}

TEST(Fields, RandomFullMoonsFieldIsCollisionFree) {
  const Scene scene = random_moons_field(1051, 1);
  ASSERT_GT(scene.targets.targets.size(), 1000u);
  EXPECT_GE(plan_and_check(scene), 0.85);
}

// With the curve between MOONS's two layers guarded (models/bodies.h), the default field still
// reaches every feasible target: where one positioner stands in another's way and has no place
// aside it can come back from, the two move together (planner/internal/pair_search.h).
TEST(Fields, GuardedDefaultFieldReachesEveryFeasibleTarget) {
  const Model model = with_body_layers(load_model("moons"));
  const Layout layout = hex_layout(1051, model.pitch_mm);
  FieldOptions o;
  o.seed = 1;
  const Scene scene = make_scene(model, layout, random_field(model, layout, o), "guarded");
  PlannerParams params;
  params.threads = 2;
  const PlanResult r = plan(make_problem(scene, params));
  int converged = 0, infeasible = 0;
  for (Outcome x : r.outcome) {
    converged += x == Outcome::kConverged;
    infeasible += x == Outcome::kInfeasible;
  }
  EXPECT_EQ(converged + infeasible, static_cast<int>(scene.targets.targets.size()));
  const CheckResult c = check_trajectory(scene, r.trajectory, 2);
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
}

// Where the way back leaves someone short, compaction runs before the finishing searches as well
// as after (planner/plan.cpp). Seed 15: the searches then place its last positioners in the
// compacted move, 1.31 lower bounds, where placed among the way back's late starters they ended
// it at 1.91. Seed 1: that order leaves its last ones at the move's end (1.70), so the other
// order is tried too and kept (1.40). With two threads the two orders run at once: the same move.
TEST(Fields, FinishedInTheCompactedMoveOrBeforeTheShorterIsKept) {
  for (const auto& [seed, at_most] : {std::pair{15, 1.35}, std::pair{1, 1.45}}) {
    const Scene scene = random_moons_field(1051, static_cast<uint64_t>(seed));
    PlannerParams params;
    params.threads = 2;
    const Problem problem = make_problem(scene, params);
    const PlanResult r = plan(problem);
    EXPECT_LE(r.makespan_s, at_most * problem.lower_bound_s) << "seed " << seed;
    for (size_t i = 0; i < r.outcome.size(); ++i)
      EXPECT_TRUE(r.outcome[i] == Outcome::kConverged || r.outcome[i] == Outcome::kInfeasible)
          << "seed " << seed << ", positioner " << scene.layout.positioners[i].id;
    const CheckResult c = check_trajectory(scene, r.trajectory, 2);
    EXPECT_TRUE(c.ok()) << "seed " << seed << ": " << c.collisions.size() << " collisions, "
                        << c.violations.size() << " violations";
    params.threads = 1;
    const PlanResult one = plan(make_problem(scene, params));
    EXPECT_TRUE(one.trajectory.alpha == r.trajectory.alpha &&
                one.trajectory.beta == r.trajectory.beta)
        << "seed " << seed << ": one thread and two plan different moves";
  }
}

// Compaction plans a few positioners again, one after another (planner/internal/compact.cpp): on
// seed 44 with open parities the longest move first leaves the next without a way at every rung
// below 1.7 lower bounds, and with the one that found no way first the move ends at 1.40.
TEST(Fields, CompactionTriesTheOneThatFoundNoWayFirst) {
  const Scene scene = random_moons_field(1051, 44, true);
  PlannerParams params;
  params.threads = 2;
  const Problem problem = make_problem(scene, params);
  const PlanResult r = plan(problem);
  EXPECT_LE(r.makespan_s, 1.45 * problem.lower_bound_s);
  for (size_t i = 0; i < r.outcome.size(); ++i)
    EXPECT_TRUE(r.outcome[i] == Outcome::kConverged || r.outcome[i] == Outcome::kInfeasible)
        << "positioner " << scene.layout.positioners[i].id;
  const CheckResult c = check_trajectory(scene, r.trajectory, 2);
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
}

class Moons2016 : public ::testing::TestWithParam<int> {};

TEST_P(Moons2016, RecordedFieldIsCollisionFree) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  const Scene scene = testing::moons_2016_scene(GetParam());
  EXPECT_GE(plan_and_check(scene), 0.85) << scene.name;
}

INSTANTIATE_TEST_SUITE_P(Fields, Moons2016, ::testing::Range(1, 10));

// The driver's move of a 2016 field lands every fiber its plan puts on target, within the
// driver's segments and rules: three units the first leg leaves holding each other are planned
// again, each group starting once its neighbours have stopped and, where the drive cannot follow
// that plan, planned slower (planner/drive.h). Before, this field's driven move left them short.
TEST(Fields, A2016FieldDrivenLandsEveryTargetOfItsPlan) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  const Scene scene = testing::moons_2016_scene(8);
  PlannerParams params;
  params.threads = 2;
  const PlanResult planned = plan(make_problem(scene, params));
  const DriveResult d = drive_plan(scene, planned.trajectory, params);
  EXPECT_GE(d.legs, 2);
  const CheckResult c = check_trajectory(scene, d.trajectory, 2);
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
  int converged = 0;
  for (Outcome o : planned.outcome) converged += o == Outcome::kConverged;
  EXPECT_EQ(c.converged, converged);
  const WaveformConversion w = waveform_from_trajectory(scene, d.trajectory);
  EXPECT_TRUE(w.violations.empty());
  EXPECT_LE(static_cast<int>(d.trajectory.samples()) - 1, scene.model.drive->max_segments);
  const std::vector<WaveformViolation> v = waveform_violations(scene.model, w.waveform);
  EXPECT_TRUE(v.empty()) << (v.empty() ? "" : v[0].message());
}

// The plan of random field 4 passes units by each other to the sample (compaction), and the
// drive, which follows it late, leaves fibers short; the plan without compaction drives every
// fiber home, so plan --drive (drive_in_place) takes that one. Its last two units (566, 692) come
// home only by going past their goals and back: each stops 20-26 steps short, fewer than the
// least speed moves, beside a neighbour already home on the side it would step back to.
TEST(Fields, ARandomFieldTheDriveCannotFollowIsDrivenFromItsPlanWithoutCompaction) {
  const Scene scene = testing::hex_scene(1051, 4);
  PlannerParams params;
  params.threads = 2;
  PlanResult planned = plan(make_problem(scene, params));
  const int reached = fibers_on_target(scene, planned.trajectory, planned.trajectory.samples() - 1);
  EXPECT_EQ(reached, 1050);
  // drive_in_place drives another plan only where the plan's own drive leaves fibers short, and
  // keeps it only where it lands more: `followed` says both happened.
  const DriveResult d = drive_in_place(scene, planned, params);
  EXPECT_EQ(d.followed, "plan without compaction");
  const CheckResult c = check_trajectory(scene, planned.trajectory, 2);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.converged, reached);
  EXPECT_EQ(d.short_ids.size(), 0u);
  EXPECT_LE(static_cast<int>(planned.trajectory.samples()) - 1, scene.model.drive->max_segments);
}

// Random field 10, planned without compaction: the drive of that plan leaves fibers short, and
// the plan at half the time step drives every one home, so plan --drive (drive_in_place) takes it.
// (With compaction, random field 8 is one where neither its plan nor the plan without compaction
// drives home and this one does: docs/performance.md, "The driver's move".)
TEST(Fields, ARandomFieldItsPlanDoesNotDriveHomeIsDrivenFromItsPlanAtHalfTheStep) {
  const Scene scene = testing::hex_scene(1051, 10);
  PlannerParams params;
  params.threads = 2;
  params.compact = false;
  PlanResult planned = plan(make_problem(scene, params));
  const int reached = fibers_on_target(scene, planned.trajectory, planned.trajectory.samples() - 1);
  EXPECT_EQ(reached, 1051);
  const DriveResult d = drive_in_place(scene, planned, params);
  EXPECT_EQ(d.followed, "plan at half the time step");
  EXPECT_TRUE(d.short_ids.empty());
  const CheckResult c = check_trajectory(scene, planned.trajectory, 2);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.converged, reached);
  EXPECT_LE(static_cast<int>(planned.trajectory.samples()) - 1, scene.model.drive->max_segments);
}

// Random field `seed`, planned with `params`: its plan reaches `reached` fibers, and drive_plan
// lands every one of them within the driver's rules and segments, collision free.
void expect_driven_home(uint64_t seed, int reached, PlannerParams params = {}) {
  const Scene scene = testing::hex_scene(1051, seed);
  params.threads = 2;
  const PlanResult planned = plan(make_problem(scene, params));
  EXPECT_EQ(fibers_on_target(scene, planned.trajectory, planned.trajectory.samples() - 1), reached);
  const DriveResult d = drive_plan(scene, planned.trajectory, params);
  EXPECT_TRUE(d.short_ids.empty()) << d.short_ids.size() << " short, the first " << d.short_ids[0];
  const CheckResult c = check_trajectory(scene, d.trajectory, 2);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.converged, reached);
  EXPECT_LE(static_cast<int>(d.trajectory.samples()) - 1, scene.model.drive->max_segments);
}

// Random field 25: its plan, the plan without compaction and the plan at half the time step each
// drive with fibers left short (units 27 and 827, held beside a neighbour's quick turn; 1046 of
// 1048, docs/performance.md "The driver's move"), and the plan at half the time step without
// compaction, the last drive_in_place tries, drives every one home. (drive_in_place itself takes
// a minute here, four plans and their drives: the release pass's budget has no room for it.)
TEST(Fields, ARandomFieldsPlanAtHalfTheStepWithoutCompactionDrivesHome) {
  PlannerParams params;
  params.dt_s /= 2;
  params.compact = false;
  expect_driven_home(25, 1048, params);  // of 1048 feasible
}

// Random field 7: two units the drive brakes beside their goals, at rest a few steps short (fewer
// than the least speed moves) with the way back blocked by a neighbour already home, land by
// going past the goal and back (before, they held there and the field's drive left them short).
TEST(Fields, ARandomFieldsLastUnitsGoPastTheirGoalsWhereSteppingBackIsBlocked) {
  expect_driven_home(7, 1050);
}

// Random field 20: unit 130 is braked 66 alpha and 132 beta steps short of its goal; both joints
// going in together meet a neighbour, and the leg planned again from there asks the same. Held at
// rest, it tries one joint at a time, and lands.
TEST(Fields, ARandomFieldsUnitHeldBesideItsGoalGoesInOneJointAtATime) {
  expect_driven_home(20, 1050);
}

// Random field 27: unit 38 stops 27 alpha steps short of its goal with its alpha hard stop 40
// steps behind it, so it cannot step back and come in; it goes past its goal and comes back
// (before, it stood there: wanting no move, the guard never held it to try another way).
TEST(Fields, ARandomFieldsUnitWithItsHardStopBehindItGoesPastItsGoal) {
  expect_driven_home(27, 1050);
}

TEST(Fields, OutputIsBitIdenticalForOneAndTwoThreads) {
  const Scene scene = random_moons_field(300, 9);
  std::string text[2];
  for (int threads : {1, 2}) {
    PlannerParams params;
    params.threads = threads;
    const PlanResult r = plan(make_problem(scene, params));
    const std::string path = testing::temp_dir() + "/traj.csv";
    write_trajectory(path, r.trajectory, scene.layout);
    text[threads - 1] = testing::read_text(path);
  }
  EXPECT_GT(text[0].size(), 10000u);
  EXPECT_TRUE(text[0] == text[1]) << "trajectories differ between 1 and 2 threads";
}

}  // namespace
}  // namespace fibertwin
