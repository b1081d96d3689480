// make_plannable: what a plan cannot start from (start poses that touch, targets beyond the hard
// stops in every allowed parity) is refused with its file and line, or with --skip-invalid left
// out and listed, in this one place.
#include <gtest/gtest.h>

#include "models/error.h"
#include "models/model.h"
#include "models/units.h"
#include "scenes/validate.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

LayoutEntry unit(int id, double x, std::optional<JointPose> start = std::nullopt) {
  return testing::layout_entry(id, Vec2(x, 0), start, true, 0, id + 1);
}

Target target(int id, Vec2 at, std::optional<Parity> parity) {
  return testing::target(id, at, parity, id + 1);
}

Scene scene_of(std::vector<LayoutEntry> units, std::vector<Target> targets) {
  return testing::moons_scene(std::move(units), std::move(targets), "l.csv", "t.csv");
}

// MOONS's beta stops at 30 degrees from extended: a fiber 24.8 mm out needs beta 15.6 degrees
// in one parity (beyond the stop) and 344.4 in the other.
TEST(Plannable, ATargetBeyondTheHardStopsInItsParityIsRefusedOrDropped) {
  int unreachable = 0;
  for (Parity parity : {Parity::kR, Parity::kL}) {
    Scene s = scene_of({unit(1, 0)}, {target(1, Vec2(24.8, 0), parity)});
    if (!target_poses(s, 0).empty()) {
      EXPECT_NO_THROW(make_plannable(s, false));
      continue;
    }
    ++unreachable;
    FIBERTWIN_EXPECT_THROWS_MESSAGE(make_plannable(s, false), InputError,
                                    "t.csv:2: 1 target(s) unreachable within the joint ranges (and "
                                    "keep-out) in every allowed parity (ids 1)");
    make_plannable(s, true);
    EXPECT_EQ(s.target_of[0], -1);
    ASSERT_EQ(s.skipped.size(), 1u);
    EXPECT_EQ(s.skipped[0].what, "target");
    EXPECT_EQ(s.skipped[0].where, "t.csv:2");
  }
  EXPECT_EQ(unreachable, 1);  // exactly one parity is beyond the stop
  // With the parity open the other one reaches it.
  Scene open = scene_of({unit(1, 0)}, {target(1, Vec2(24.8, 0), std::nullopt)});
  EXPECT_EQ(target_poses(open, 0).size(), 1u);
  EXPECT_NO_THROW(make_plannable(open, false));
}

TEST(Plannable, StartPosesThatTouchAreRefusedOrBothDisabledOnce) {
  // Both arms extended towards each other, 25.2587 mm apart: the fibers overlap.
  const JointPose out{0, 360 * kRadPerDeg}, in{180 * kRadPerDeg, 360 * kRadPerDeg};
  Scene s = scene_of({unit(1, 0, out), unit(2, 25.2587, in), unit(3, 60)},
                     {target(1, Vec2(0, 10), std::nullopt), target(3, Vec2(60, 12), std::nullopt)});
  ASSERT_EQ(start_collisions(s), (std::vector<std::pair<int, int>>{{0, 1}}));
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      make_plannable(s, false), InputError,
      "l.csv:2: positioners 1 and 2 already collide in their start poses");
  make_plannable(s, true);
  EXPECT_FALSE(s.layout.positioners[0].enabled);
  EXPECT_FALSE(s.layout.positioners[1].enabled);
  EXPECT_TRUE(s.layout.positioners[2].enabled);
  EXPECT_EQ(s.target_of[0], -1);
  EXPECT_GE(s.target_of[2], 0);
  ASSERT_EQ(s.skipped.size(), 2u);
  EXPECT_EQ(s.skipped[0].reason, "start pose collides with positioner 2 (disabled)");
  EXPECT_EQ(s.skipped[1].reason, "start pose collides with positioner 1 (disabled)");
  // The accepted contact is no longer a collision: a second pass changes nothing.
  EXPECT_TRUE(start_collisions(s).empty());
  make_plannable(s, false);
  EXPECT_EQ(s.skipped.size(), 2u);
}

}  // namespace
}  // namespace fibertwin
