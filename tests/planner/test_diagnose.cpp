// Deadlock diagnosis (planner/diagnose.h): kinds, blockers and since when.
#include <filesystem>

#include <gtest/gtest.h>

#include "planner/check.h"
#include "planner/planner.h"
#include "scenes/scene.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

constexpr double kPitch = 25.2587;

TEST(Diagnose, ATargetUnderADisabledNeighboursArmIsInfeasibleBeforeTheMove) {
  // Unit 2 is disabled with its fiber holder parked on unit 1's target: unit 1 can never arrive,
  // and a disabled unit never gives way, so that is known before the move (it was found as a
  // "target occupied" deadlock after it).
  const Model model = load_model("moons");
  const Vec2 target_position(12, 8);
  const Arm arm2 = make_arm(model, {kPitch, 0}, 0);
  const auto parked = inverse_kinematics(arm2, target_position, Parity::kR, model.alpha.datum);
  ASSERT_TRUE(parked);
  Layout layout;
  layout.origin = "test layout";
  layout.positioners = {testing::layout_entry(1, {0, 0}, std::nullopt, true),
                        testing::layout_entry(2, {kPitch, 0}, *parked, false)};
  TargetSet targets;
  targets.origin = "test targets";
  Target t;
  t.id = 1;
  t.position = target_position;
  targets.targets = {t};
  const Scene s = make_scene(model, layout, targets, "occupied");
  const Problem p = make_problem(s, PlannerParams{});
  ASSERT_EQ(p.kind[0], GoalKind::kInfeasible);
  EXPECT_EQ(p.blocked_by[0], 2);
  const PlanResult r = plan(p);
  EXPECT_EQ(r.outcome[0], Outcome::kInfeasible);
  EXPECT_TRUE(r.deadlocks.empty());
  // It holds: nothing moves.
  EXPECT_EQ(r.trajectory.pose(r.trajectory.samples() - 1, 0), r.trajectory.pose(0, 0));
}

TEST(Diagnose, EachKindOnASmallFieldAndTheWayBackResolvesIt) {
  // Generated fields (every positioner targeted, the clearing parities written) on which the
  // forward descent leaves a positioner short for each reason; found by a sweep of seeds 1-400.
  struct Case {
    int n;
    uint64_t seed;
    int stuck;
    const char* kind;
    std::vector<int> blockers;
  };
  const std::vector<Case> cases = {
      {7, 8, 6, "head-on pair", {5}},
      {7, 45, 4, "target occupied", {2}},
      {7, 5, 4, "converged neighbour in the way", {5}},
      {7, 44, 6, "zones", {}},
      {7, 63, 4, "out of time", {3}},
      {19, 77, 4, "chain", {3}},
  };
  for (const Case& c : cases) {
    const std::string name = "hex " + std::to_string(c.n) + " seed " + std::to_string(c.seed);
    const Scene s = testing::hex_scene(c.n, c.seed);
    PlannerParams forward;
    forward.reverse = false;
    forward.finish = false;  // the descent alone
    forward.compact = false;
    const PlanResult f = plan(make_problem(s, forward));
    const Deadlock* found = nullptr;
    for (const Deadlock& d : f.deadlocks)
      if (s.layout.positioners[d.index].id == c.stuck) found = &d;
    ASSERT_NE(found, nullptr) << name << ": " << c.stuck << " arrives going forward";
    EXPECT_EQ(found->kind, c.kind) << name;
    EXPECT_EQ(found->blockers, c.blockers) << name;
    const PlanResult r = plan(make_problem(s, PlannerParams{}));
    EXPECT_TRUE(r.deadlocks.empty()) << name << ": " << r.deadlocks.size() << " left short";
    EXPECT_TRUE(check_trajectory(s, r.trajectory).ok()) << name;
  }
}

// A MOONS software test case (VLT-TRE-MON-14620-3010), `n` positioners, case `k`.
Scene moons_case(int n, int k) {
  const std::string dir = testing::shared_data(
      "moons/from_Stefano/VLT-TRE-MON-14620-3010 Fibre Positioner Software Test Cases/");
  const std::string targets =
      dir + "targets_" + std::to_string(n) + "fp_case_" + std::to_string(k) + ".txt";
  const Model model = load_model("moons");
  const Layout layout =
      read_any_layout(dir + "config_" + std::to_string(n) + "fp_cases.cfg", model);
  return make_scene(model, layout, read_any_targets(targets, layout), targets);
}

TEST(Diagnose, TheMoonsDeadlockCasesNameTheNeighbourInTheWayAndTheWayBackResolvesThem) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  // Cases written to provoke deadlocks: going forward, a positioner stops against a neighbour
  // that has already arrived; planned backwards, every positioner arrives.
  struct Case {
    int n, k, stuck, blocker;  // ids
  };
  for (const Case& c : {Case{2, 1, 15, 14}, Case{2, 14, 15, 14}, Case{6, 1, 4, 3},
                        Case{19, 0, 16, 17}, Case{19, 4, 1, 5}, Case{19, 9, 12, 4}}) {
    const std::string name = std::to_string(c.n) + "fp case " + std::to_string(c.k);
    const Scene s = moons_case(c.n, c.k);
    PlannerParams forward;
    forward.reverse = false;
    forward.finish = false;  // the descent alone
    forward.compact = false;
    const PlanResult f = plan(make_problem(s, forward));
    ASSERT_EQ(f.deadlocks.size(), 1u) << name;
    const Deadlock& d = f.deadlocks[0];
    EXPECT_EQ(s.layout.positioners[d.index].id, c.stuck) << name;
    EXPECT_EQ(d.kind, "converged neighbour in the way") << name;
    EXPECT_EQ(d.blockers, std::vector<int>{c.blocker}) << name;
    const PlanResult r = plan(make_problem(s, PlannerParams{}));
    EXPECT_TRUE(r.deadlocks.empty()) << name << ": " << r.deadlocks.size() << " left short";
    EXPECT_TRUE(check_trajectory(s, r.trajectory).ok()) << name;
  }
}

}  // namespace
}  // namespace fibertwin
