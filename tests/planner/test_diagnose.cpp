// Deadlock diagnosis (planner/diagnose.h): kinds, blockers and since when.
#include <gtest/gtest.h>

#include "planner/planner.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

constexpr double kPitch = 25.2587;

TEST(Diagnose, ATargetUnderADisabledNeighboursArmIsOccupied) {
  // Unit 2 is disabled with its fiber holder parked on unit 1's target: unit 1 can never arrive.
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
  ASSERT_EQ(p.kind[0], GoalKind::kTarget);
  const PlanResult r = plan(p);
  EXPECT_EQ(r.outcome[0], Outcome::kDeadlocked);
  ASSERT_EQ(r.deadlocks.size(), 1u);
  EXPECT_EQ(r.deadlocks[0].kind, "target occupied");
  EXPECT_EQ(r.deadlocks[0].blockers, std::vector<int>{2});
  EXPECT_LE(r.deadlocks[0].since_s, r.makespan_s);
}

}  // namespace
}  // namespace fibertwin
