// Capsule distances against analytic values (as Bullet tests its distance routines), and the
// swept check against dense sampling.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/envelope.h"
#include "models/random.h"
#include "scenes/generate.h"

namespace fibertwin {
namespace {

// A MOONS pose anywhere within the hard stops (alpha -90..270, beta 30..360 degrees).
JointPose random_pose(uint64_t& rng) {
  const double deg = std::numbers::pi / 180;
  return {(-90 + 360 * unit_uniform(rng)) * deg, (30 + 330 * unit_uniform(rng)) * deg};
}

// `q` turned by up to half of `span_deg` either way on each joint: the end of a short motion.
JointPose nudged(uint64_t& rng, const JointPose& q, double span_deg) {
  const double deg = std::numbers::pi / 180;
  return {q.alpha + (unit_uniform(rng) - 0.5) * span_deg * deg,
          q.beta + (unit_uniform(rng) - 0.5) * span_deg * deg};
}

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

TEST(Envelope, OneCapsuleConstructionFromTheArmFrame) {
  // layer_capsule, frame_capsule of arm_frame (what the planner's step uses) and the kinematics
  // agree: bit for bit for the first two, the fibre on the axis at s = l2 for the last.
  const Model model = load_model("moons");
  uint64_t state = 7;
  for (int k = 0; k < 200; ++k) {
    const Arm arm = make_arm(model, {100 * unit_uniform(state), 100 * unit_uniform(state)},
                             6.28 * unit_uniform(state));
    const JointPose q{-3 + 6 * unit_uniform(state), 6 * unit_uniform(state)};
    for (const EnvelopeLayer& layer : model.layers) {
      const Capsule a = layer_capsule(arm, layer, q), b = frame_capsule(arm_frame(arm, q), layer);
      EXPECT_EQ(a.a.x(), b.a.x());
      EXPECT_EQ(a.a.y(), b.a.y());
      EXPECT_EQ(a.b.x(), b.b.x());
      EXPECT_EQ(a.b.y(), b.b.y());
      EXPECT_EQ(a.radius, b.radius);
    }
    EnvelopeLayer at_fiber{"fiber", arm.l2, arm.l2, 0, 0, 0};
    EXPECT_LT((layer_capsule(arm, at_fiber, q).a - fiber_position(arm, q)).norm(), 1e-12);
  }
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
  uint64_t rng = 7;
  int collisions = 0;
  for (int k = 0; k < 300; ++k) {
    JointPose a0 = random_pose(rng), b0 = random_pose(rng);
    const JointPose a1 = nudged(rng, a0, 10), b1 = nudged(rng, b0, 10);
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

TEST(Envelope, SweptCheckGivenTheEndCapsulesAnswersAsWithout) {
  // The timed search hands swept_clear the capsules it keeps at each sample; the answer must be
  // the one swept_clear reaches alone, on motions near the threshold and on holds.
  const Model model = load_model("moons");
  const Arm a = make_arm(model, Vec2(0, 0), 0), b = make_arm(model, Vec2(model.pitch_mm, 0), 0);
  uint64_t rng = 11;
  int clear = 0, not_clear = 0;
  for (int k = 0; k < 3000; ++k) {
    const JointPose a0 = random_pose(rng), b0 = random_pose(rng);
    const bool hold = k % 3 == 0;
    const JointPose a1 = hold ? a0 : nudged(rng, a0, 4);
    const JointPose b1 = nudged(rng, b0, 4);
    const Motion ma{&a, a0, a1}, mb{&b, b0, b1};
    for (const EnvelopeLayer& layer : model.layers) {
      const Capsule ca0 = layer_capsule(a, layer, a0), ca1 = layer_capsule(a, layer, a1);
      const Capsule cb0 = layer_capsule(b, layer, b0), cb1 = layer_capsule(b, layer, b1);
      // A threshold near the pair's clearance, so that the bisection runs.
      const double threshold = std::max(0.0, capsule_clearance(ca0, cb0) - 0.05);
      const bool alone = swept_clear(ma, mb, layer, threshold);
      EXPECT_EQ(swept_clear(ma, mb, layer, threshold, KnownCapsules{&ca0, &ca1, &cb0, &cb1}),
                alone);
      EXPECT_EQ(swept_clear(ma, mb, layer, threshold, KnownCapsules{&ca0, nullptr, &cb0, nullptr}),
                alone);
      ++(alone ? clear : not_clear);
    }
  }
  EXPECT_GT(clear, 100);
  EXPECT_GT(not_clear, 100);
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

// Dense sampling of every (s, u) timing of two motions: the truth swept_apart must respect.
double dense_apart(const Arm& a, const Arm& b, const EnvelopeLayer& layer, const Motion& ma,
                   const Motion& mb, int samples) {
  double least = 1e300;
  for (int i = 0; i <= samples; ++i)
    for (int j = 0; j <= samples; ++j) {
      const double s = double(i) / samples, u = double(j) / samples;
      const JointPose pa{ma.from.alpha + (ma.to.alpha - ma.from.alpha) * s,
                         ma.from.beta + (ma.to.beta - ma.from.beta) * s};
      const JointPose pb{mb.from.alpha + (mb.to.alpha - mb.from.alpha) * u,
                         mb.from.beta + (mb.to.beta - mb.from.beta) * u};
      least = std::min(least,
                       capsule_clearance(layer_capsule(a, layer, pa), layer_capsule(b, layer, pb)));
    }
  return least;
}

TEST(Envelope, ApartCheckNeverPassesATimingThatTouches) {
  const Model model = load_model("moons");
  const Arm a = make_arm(model, Vec2(0, 0), 0), b = make_arm(model, Vec2(model.pitch_mm, 0), 0);
  uint64_t rng = 11;
  int refused = 0, proved = 0;
  for (int k = 0; k < 160; ++k) {
    const JointPose a0 = random_pose(rng), b0 = random_pose(rng);
    const Motion ma{&a, a0, nudged(rng, a0, 6)};
    const Motion mb{&b, b0, nudged(rng, b0, 6)};
    for (const EnvelopeLayer& layer : model.layers) {
      const double dense = dense_apart(a, b, layer, ma, mb, 80);
      const double threshold = 0.02;
      const bool apart = swept_apart(ma, mb, layer, threshold);
      if (apart) {
        ++proved;
        EXPECT_GE(dense, threshold - 1e-9);
        // Apart for every timing implies clear for the synchronous one.
        EXPECT_TRUE(swept_clear(ma, mb, layer, threshold));
      }
      if (dense < threshold) {
        ++refused;
        EXPECT_FALSE(apart);
      }
      // Conservative by no more than the resolution plus the sampling step of dense_apart.
      if (dense > threshold + 0.05) {
        EXPECT_TRUE(apart) << "dense " << dense;
      }
    }
  }
  EXPECT_GT(refused, 5);
  EXPECT_GT(proved, 60);
}

TEST(Envelope, FollowingIntoTheSpaceANeighbourLeavesIsNotApart) {
  // b's fiber holder chases a's as a turns away: clear when both move together, but if a's
  // command is dropped (a holds) b runs into it.
  const Model model = load_model("moons");
  const Arm a = make_arm(model, Vec2(0, 0), 0), b = make_arm(model, Vec2(model.pitch_mm, 0), 0);
  const double deg = std::numbers::pi / 180;
  const EnvelopeLayer& upper = model.layers[0];
  // Found by a random search over pose pairs: clear when both move together, not when a holds.
  const Motion ma{&a, {163.8 * deg, 206.5 * deg}, {158.7 * deg, 206.5 * deg}};
  const Motion mb{&b, {170.9 * deg, 319.7 * deg}, {178.8 * deg, 319.7 * deg}};
  const Motion held{&a, ma.from, ma.from};
  ASSERT_GT(capsule_clearance(layer_capsule(a, upper, ma.from), layer_capsule(b, upper, mb.from)),
            1.0);
  ASSERT_TRUE(swept_clear(ma, mb, upper, 0.02));
  ASSERT_FALSE(swept_clear(held, mb, upper, 0.0));
  EXPECT_FALSE(swept_apart(ma, mb, upper, 0.02));
  EXPECT_FALSE(swept_apart(held, mb, upper, 0.0));
}

TEST(Envelope, ApartWithOneUnitHoldingIsTheSweptCheck) {
  const Model model = load_model("moons");
  const Arm a = make_arm(model, Vec2(0, 0), 0), b = make_arm(model, Vec2(model.pitch_mm, 0), 0);
  const double deg = std::numbers::pi / 180;
  uint64_t rng = 5;
  int agree = 0;
  for (int k = 0; k < 200; ++k) {
    const JointPose a0 = random_pose(rng), b0 = random_pose(rng);
    const Motion held{&a, a0, a0};
    const Motion mb{&b, b0, {b0.alpha + 5 * deg, b0.beta - 5 * deg}};
    for (const EnvelopeLayer& layer : model.layers) {
      const SweptClearance truth = swept_min_clearance(held, mb, layer, 1e-5);
      if (std::abs(truth.value - 0.02) < 2e-3) continue;  // within the resolutions
      EXPECT_EQ(swept_apart(held, mb, layer, 0.02), truth.value >= 0.02) << truth.value;
      ++agree;
    }
  }
  EXPECT_GT(agree, 300);
}

}  // namespace
}  // namespace fibertwin
