// The twin on the models' 3-D bodies (issue 13, items 1, 2 and 5): contacts in 3-D between named
// links, never earlier than on the envelope that contains the bodies, and a contact the envelope
// cannot see where the bodies leave it.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/envelope.h"
#include "models/error.h"
#include "planner/check.h"
#include "tests/testing/helpers.h"
#include "tests/twin/pair_moves.h"
#include "twin/twin.h"

namespace fibertwin {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

using testing::linear_move;
using testing::pair_scene;

TwinOptions on_bodies() {
  TwinOptions o;
  o.bodies = true;
  return o;
}

TEST(TwinBodies, HeadOnFiberHoldersTouchAsFiberHoldersNoEarlierThanTheirEnvelope) {
  const Scene s = pair_scene({0, 0}, {46, 0});
  const Trajectory tr =
      linear_move({{0, kPi}, {kPi, kPi}}, {{0, 2 * kPi}, {kPi, 2 * kPi}}, 180 / 20.0, 0.05);
  const ReplayResult envelope = replay(s, tr, TwinOptions{});
  const ReplayResult bodies = replay(s, tr, on_bodies());
  ASSERT_EQ(envelope.contacts.size(), 1u);
  ASSERT_FALSE(bodies.contacts.empty());
  bool holders = false;
  for (const ContactEpisode& c : bodies.contacts) {
    EXPECT_EQ(c.layer, -1);
    // Contained bodies touch no earlier than the capsules that contain them.
    EXPECT_GE(c.first_s, envelope.contacts[0].first_s - 1e-9) << contact_surfaces(s.model, c);
    holders |= contact_surfaces(s.model, c) == "fiber_holder/fiber_holder";
  }
  EXPECT_TRUE(holders);
  for (const ContactEpisode& c : bodies.contacts)
    if (contact_surfaces(s.model, c) == "fiber_holder/fiber_holder") {
      // The holders' round ends (1.9 mm about each fiber) on one axis: 3.8 mm deep at most.
      EXPECT_NEAR(-c.deepest.distance_mm, 3.8, 0.01);
      EXPECT_GE(c.deepest.z_mm, 7.0 - 1e-6);
      EXPECT_LE(c.deepest.z_mm, 11.0 + 1e-6);
    }
}

TEST(TwinBodies, AFiberHolderPassesOverItsNeighboursLowerArmInThreeDToo) {
  const Scene s = pair_scene({0, 0}, {16, -10.5});
  const Trajectory tr =
      linear_move({{0, kPi}, {kPi, kPi / 2}}, {{0, 2 * kPi}, {kPi, kPi / 2}}, 9.0, 0.05);
  const ReplayResult r = replay(s, tr, on_bodies());
  EXPECT_TRUE(r.contacts.empty());
  for (const ContactEpisode& c : r.contacts)
    ADD_FAILURE() << contact_surfaces(s.model, c) << " at " << c.first_s << " s, "
                  << c.deepest.distance_mm << " mm, z " << c.deepest.z_mm;
}

// Two MOONS arms whose curves cross at mid-arm (10.5 mm from both elbows, at 140 degrees): both
// layers' capsules are 0.69 mm apart, so the planner and `check` call the pair clear, but the
// two curves are one height there and touch. Found by a search over the joint angles.
TEST(TwinBodies, CurvesCrossingMidArmTouchWhereTheEnvelopeSeesNothing) {
  const Scene s = pair_scene({0, 0}, {25.2587, 0});
  const JointPose a{330 * kDeg - 2 * kPi, 46 * kDeg}, b{107.2922 * kDeg, 128.7078 * kDeg};
  const Trajectory hold = linear_move({a, b}, {a, b}, 0.2, 0.05);
  for (const EnvelopeLayer& l : s.model.layers)
    EXPECT_GT(capsule_clearance(layer_capsule(s.arms[0], l, a), layer_capsule(s.arms[1], l, b)),
              0.6)
        << l.name;
  EXPECT_TRUE(check_trajectory(s, hold).collisions.empty());
  EXPECT_TRUE(replay(s, hold, TwinOptions{}).contacts.empty());
  const ReplayResult r = replay(s, hold, on_bodies());
  ASSERT_FALSE(r.contacts.empty());
  // The twin says so beside the contact: the envelope at the same poses is 0.69 mm clear.
  EXPECT_GT(r.envelope_min_clearance_mm, 0.6);
  for (const ContactEpisode& c : r.contacts) {
    // Where the curves are: between the lower layer's top and the upper's bottom.
    EXPECT_GT(c.deepest.z_mm, 6.0 - 1e-6) << contact_surfaces(s.model, c);
    EXPECT_LT(c.deepest.z_mm, 7.0 + 1e-6) << contact_surfaces(s.model, c);
  }
  EXPECT_EQ(contact_surfaces(s.model, r.contacts[0]).find("beta_arm"), 0u);
}

TEST(TwinBodies, AModelWithoutBodiesIsRefused) {
  Model m = load_model("moons");
  m.bodies.clear();
  const Scene s = pair_scene({0, 0}, {46, 0}, m);
  const Trajectory tr = linear_move({{0, kPi}, {kPi, kPi}}, {{0, kPi}, {kPi, kPi}}, 0.1, 0.05);
  FIBERTWIN_EXPECT_THROWS_MESSAGE(replay(s, tr, on_bodies()), InputError,
                                  "states no 3-D bodies on its arms");
}

}  // namespace
}  // namespace fibertwin
