// Capsule distances against analytic values (as Bullet tests its distance routines), and the
// swept check against dense sampling.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/envelope.h"
#include "scenes/generate.h"

namespace fibertwin {
namespace {

TEST(Envelope, SegmentDistancesMatchGeometry) {
  // Parallel, offset by 3.
  EXPECT_NEAR(segment_distance({0, 0}, {4, 0}, {1, 3}, {5, 3}), 3.0, 1e-12);
  // Crossing.
  EXPECT_NEAR(segment_distance({-1, 0}, {1, 0}, {0, -1}, {0, 1}), 0.0, 1e-12);
  // End to end, collinear with a gap of 2.
  EXPECT_NEAR(segment_distance({0, 0}, {1, 0}, {3, 0}, {5, 0}), 2.0, 1e-12);
  // End point to interior: (2, 2) to the segment y = 0.
  EXPECT_NEAR(segment_distance({2, 2}, {2, 5}, {0, 0}, {4, 0}), 2.0, 1e-12);
  // Degenerate: two points.
  EXPECT_NEAR(segment_distance({0, 0}, {0, 0}, {3, 4}, {3, 4}), 5.0, 1e-12);
  // Skewed: from (0,0)-(1,1) to (3,0)-(3,5): closest (1,1)-(3,1).
  EXPECT_NEAR(segment_distance({0, 0}, {1, 1}, {3, 0}, {3, 5}), 2.0, 1e-12);
}

TEST(Envelope, CapsuleClearanceSubtractsBothRadii) {
  const Capsule a{{0, 0}, {4, 0}, 2.0}, b{{0, 5}, {4, 5}, 1.75};
  EXPECT_NEAR(capsule_clearance(a, b), 1.25, 1e-12);
  const Capsule c{{0, 3}, {4, 3}, 1.75};
  EXPECT_NEAR(capsule_clearance(a, c), -0.75, 1e-12);
}

TEST(Envelope, SweptCheckNeverMissesWhatDenseSamplingFinds) {
  const Model model = load_model("moons");
  const Arm a = make_arm(model, Vec2(0, 0), 0), b = make_arm(model, Vec2(model.pitch_mm, 0), 0);
  const double deg = std::numbers::pi / 180;
  uint64_t rng = 7;
  int collisions = 0;
  for (int k = 0; k < 300; ++k) {
    auto random_pose = [&]() {
      return JointPose{(-90 + 360 * unit_uniform(rng)) * deg, (30 + 330 * unit_uniform(rng)) * deg};
    };
    JointPose a0 = random_pose(), b0 = random_pose();
    JointPose a1{a0.alpha + (unit_uniform(rng) - 0.5) * 10 * deg,
                 a0.beta + (unit_uniform(rng) - 0.5) * 10 * deg};
    JointPose b1{b0.alpha + (unit_uniform(rng) - 0.5) * 10 * deg,
                 b0.beta + (unit_uniform(rng) - 0.5) * 10 * deg};
    const Motion ma{&a, a0, a1}, mb{&b, b0, b1};
    for (const EnvelopeLayer& layer : model.layers) {
      double dense = 1e300;
      for (int s = 0; s <= 2000; ++s) {
        const double t = s / 2000.0;
        const JointPose pa{a0.alpha + (a1.alpha - a0.alpha) * t, a0.beta + (a1.beta - a0.beta) * t};
        const JointPose pb{b0.alpha + (b1.alpha - b0.alpha) * t, b0.beta + (b1.beta - b0.beta) * t};
        dense = std::min(
            dense, capsule_clearance(layer_capsule(a, layer, pa), layer_capsule(b, layer, pb)));
      }
      const SweptClearance swept = swept_min_clearance(ma, mb, layer, 1e-4);
      EXPECT_LE(swept.lower, dense + 1e-9);
      EXPECT_LE(swept.value, dense + 1e-3);  // sampling at 1/2000 of a 10-degree move
      if (dense < 0) {
        ++collisions;
        EXPECT_FALSE(swept_clear(ma, mb, layer, 0.0));
      }
      if (swept_clear(ma, mb, layer, 0.0)) {
        EXPECT_GE(dense, 0.0);
      }
    }
  }
  EXPECT_GT(collisions, 5);  // the test exercises colliding motions, too
}

TEST(Envelope, AMotionThatCollidesOnlyMidwayIsCaught) {
  // Two fiber holders pass through each other: clear at both ends, overlapping in the middle.
  const Model model = load_model("moons");
  const Arm a = make_arm(model, Vec2(0, 0), 0), b = make_arm(model, Vec2(40, 0), 0);
  const double deg = std::numbers::pi / 180;
  const EnvelopeLayer& upper = model.layers[0];
  const Motion ma{&a, {-40 * deg, 0}, {40 * deg, 0}};
  const Motion mb{&b, {180 * deg, 0}, {180 * deg, 0}};
  EXPECT_GT(capsule_clearance(layer_capsule(a, upper, ma.from), layer_capsule(b, upper, mb.from)),
            0);
  EXPECT_GT(capsule_clearance(layer_capsule(a, upper, ma.to), layer_capsule(b, upper, mb.to)), 0);
  EXPECT_FALSE(swept_clear(ma, mb, upper, 0.0));
  EXPECT_LT(swept_min_clearance(ma, mb, upper).value, 0.0);
}

}  // namespace
}  // namespace fibertwin
