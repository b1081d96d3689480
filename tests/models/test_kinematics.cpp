// Forward and inverse kinematics agree for every built-in model (Pinocchio-style round trips).
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/kinematics.h"
#include "scenes/generate.h"

namespace fibertwin {
namespace {

class KinematicsRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(KinematicsRoundTrip, InverseOfForwardGivesTheFiberBack) {
  const Model model = load_model(GetParam());
  const Arm arm = make_arm(model, Vec2(12.5, -3.0), 0.3);
  uint64_t rng = 42;
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const JointPose pose{arm.alpha.min + (arm.alpha.max - arm.alpha.min) * unit_uniform(rng),
                         arm.beta.min + (arm.beta.max - arm.beta.min) * unit_uniform(rng)};
    if (std::abs(std::sin(pose.beta)) < 1e-3) continue;  // singular: the parity is undefined
    const Vec2 fiber = fiber_position(arm, pose);
    const auto solved = inverse_kinematics(arm, fiber, parity_of(pose.beta), pose.alpha);
    ASSERT_TRUE(solved.has_value()) << "pose " << pose.alpha << ", " << pose.beta;
    EXPECT_NEAR((fiber_position(arm, *solved) - fiber).norm(), 0.0, 1e-9);
    EXPECT_NEAR(solved->beta, pose.beta, 1e-7);
    EXPECT_NEAR(solved->alpha, pose.alpha, 1e-7);
    ++checked;
  }
  EXPECT_GT(checked, 1900);
}

TEST_P(KinematicsRoundTrip, BothParitiesReachTheSamePoint) {
  const Model model = load_model(GetParam());
  const Arm arm = make_arm(model, Vec2::Zero(), 0);
  const double r = 0.5 * (model.patrol_inner_mm() + model.patrol_outer_mm());
  const Vec2 target(r * std::cos(0.7), r * std::sin(0.7));
  for (Parity parity : {Parity::kR, Parity::kL}) {
    const auto pose = inverse_kinematics(arm, target, parity, 0.0);
    if (!pose) continue;  // outside the hard stops for this model
    EXPECT_EQ(parity_of(pose->beta), parity);
    EXPECT_NEAR((fiber_position(arm, *pose) - target).norm(), 0.0, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(BuiltinModels, KinematicsRoundTrip,
                         ::testing::Values("moons", "desi", "pfs", "sdssv"));

TEST(Kinematics, FoldedMoonsDatumPutsTheFiberNineMillimetresBelowTheBase) {
  // The 2016 MOONS configuration's default fibre positions: 9 mm from the base towards -y.
  const Model model = load_model("moons");
  const Arm arm = make_arm(model, Vec2(100, 50), 0);
  const Vec2 fiber = fiber_position(arm, {model.alpha.datum, model.beta.datum});
  EXPECT_NEAR(fiber.x(), 100.0, 1e-12);
  EXPECT_NEAR(fiber.y(), 41.0, 1e-12);
}

TEST(Kinematics, TargetsOutsideThePatrolAnnulusHaveNoSolution) {
  const Model model = load_model("moons");
  const Arm arm = make_arm(model, Vec2::Zero(), 0);
  EXPECT_FALSE(inverse_kinematics(arm, Vec2(25.2, 0), Parity::kR, 0));
  EXPECT_FALSE(inverse_kinematics(arm, Vec2(8.8, 0), Parity::kL, 0));
  EXPECT_TRUE(inverse_kinematics(arm, Vec2(20, 0), Parity::kR, 0));
}

TEST(Kinematics, TargetsOnTheAnnulusEdgeGetTheNearestPose) {
  // MOONS test case 6fp 1 puts a target at 25.000 mm: reachable, the arm fully extended.
  const Model model = load_model("moons");
  const Arm arm = make_arm(model, Vec2::Zero(), 0);
  const auto pose = inverse_kinematics(arm, Vec2(25.00001, 0), Parity::kR, 0);
  ASSERT_TRUE(pose);
  EXPECT_LT((fiber_position(arm, *pose) - Vec2(25.00001, 0)).norm(), 1e-4);
  EXPECT_TRUE(inverse_kinematics(arm, Vec2(25.05, 0), Parity::kR, 0));
}

TEST(Kinematics, MoveTimeIsTheSlowerAxisAtFullSpeed) {
  const Model model = load_model("moons");
  const Arm arm = make_arm(model, Vec2::Zero(), 0);
  const double deg = std::numbers::pi / 180;
  // 166.8 degrees of alpha at 16.68 deg/s: 10 s; 45 degrees of beta at 22.5 deg/s: 2 s.
  EXPECT_NEAR(move_time(arm, {0, 0}, {166.8 * deg, 45 * deg}), 10.0, 1e-9);
}

}  // namespace
}  // namespace fibertwin
