// The elliptical zones and the repulsive term: analytic gradients against finite differences.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/envelope.h"
#include "planner/internal/zones.h"
#include "scenes/generate.h"

namespace fibertwin {
namespace {

TEST(Zones, ContainingEllipseHoldsTheCapsule) {
  for (auto [h, r] :
       {std::pair{2.0, 2.25}, std::pair{3.125, 2.0}, std::pair{0.0, 1.0}, std::pair{5.0, 0.5}}) {
    double a = 0, b = 0;
    containing_ellipse(h, r, &a, &b);
    for (int k = 0; k <= 720; ++k) {
      const double t = k * std::numbers::pi / 360;
      const double x = h + r * std::cos(t), y = r * std::sin(t);  // the end circle's boundary
      EXPECT_LE(x * x / (a * a) + y * y / (b * b), 1.0 + 1e-9) << "h " << h << " r " << r;
    }
    EXPECT_GE(a, h + r);
  }
}

TEST(Zones, WeightedDistanceGradientMatchesFiniteDifferences) {
  const Model model = load_model("moons");
  const std::vector<Zone> zones = make_zones(model, 0.25);
  const Arm ai = make_arm(model, Vec2(0, 0), 0.1), aj = make_arm(model, Vec2(25.2587, 0), -0.2);
  uint64_t rng = 3;
  for (int k = 0; k < 200; ++k) {
    const JointPose pi{6.28 * unit_uniform(rng), 0.5 + 5.0 * unit_uniform(rng)};
    const JointPose pj{6.28 * unit_uniform(rng), 0.5 + 5.0 * unit_uniform(rng)};
    for (const Zone& z : zones) {
      const WeightedDistance w = weighted_distance_with_gradient(ai, pi, aj, pj, z);
      EXPECT_NEAR(w.x2, weighted_distance_sq(ai, pi, aj, pj, z), 1e-12 * std::max(1.0, w.x2));
      const double h = 1e-6;
      const double fd[4] = {(weighted_distance_sq(ai, {pi.alpha + h, pi.beta}, aj, pj, z) -
                             weighted_distance_sq(ai, {pi.alpha - h, pi.beta}, aj, pj, z)) /
                                (2 * h),
                            (weighted_distance_sq(ai, {pi.alpha, pi.beta + h}, aj, pj, z) -
                             weighted_distance_sq(ai, {pi.alpha, pi.beta - h}, aj, pj, z)) /
                                (2 * h),
                            (weighted_distance_sq(ai, pi, aj, {pj.alpha + h, pj.beta}, z) -
                             weighted_distance_sq(ai, pi, aj, {pj.alpha - h, pj.beta}, z)) /
                                (2 * h),
                            (weighted_distance_sq(ai, pi, aj, {pj.alpha, pj.beta + h}, z) -
                             weighted_distance_sq(ai, pi, aj, {pj.alpha, pj.beta - h}, z)) /
                                (2 * h)};
      for (int c = 0; c < 4; ++c)
        EXPECT_NEAR(w.grad[c], fd[c], 1e-5 * std::max(1.0, std::abs(fd[c]))) << "component " << c;
    }
  }
}

TEST(Zones, RepulsionIsZeroAtTheZoneEdgeAndGrowsTowardsTheSafetyLevel) {
  const double D = 1.3, d = 0.4;
  double v = 0, s = 0;
  repulsion(D * D, D, d, &v, &s);
  EXPECT_EQ(v, 0);
  EXPECT_EQ(s, 0);
  repulsion(D * D * 0.999999, D, d, &v, &s);
  EXPECT_NEAR(v, 0, 1e-10);  // zero with zero slope at D
  double previous = 0;
  for (double x = D - 0.01; x > d + 1e-3; x -= 0.01) {
    repulsion(x * x, D, d, &v, &s);
    EXPECT_GT(v, previous);
    EXPECT_LT(s, 0);  // φ falls as x² grows: descent pushes the pair apart
    previous = v;
    // The slope against a finite difference in x².
    double v1 = 0, v2 = 0, unused = 0;
    const double e = 1e-7;
    repulsion(x * x + e, D, d, &v1, &unused);
    repulsion(x * x - e, D, d, &v2, &unused);
    EXPECT_NEAR(s, (v1 - v2) / (2 * e), 1e-4 * std::max(1.0, std::abs(s)));
  }
  repulsion(0.0, D, d, &v, &s);  // below d: clamped, finite
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_TRUE(std::isfinite(s));
}

TEST(Zones, DisjointCapsulesAreNeverBelowTheSingularLevel) {
  const Model model = load_model("moons");
  const std::vector<Zone> zones = make_zones(model, 0.25);
  const Arm ai = make_arm(model, Vec2(0, 0), 0), aj = make_arm(model, Vec2(25.2587, 0), 0);
  uint64_t rng = 11;
  for (int k = 0; k < 20000; ++k) {
    const JointPose pi{6.28 * unit_uniform(rng), 6.28 * unit_uniform(rng)};
    const JointPose pj{6.28 * unit_uniform(rng), 6.28 * unit_uniform(rng)};
    for (size_t l = 0; l < zones.size(); ++l) {
      const EnvelopeLayer& layer = model.layers[l];
      if (capsule_clearance(layer_capsule(ai, layer, pi), layer_capsule(aj, layer, pj)) < 0)
        continue;
      EXPECT_GT(std::sqrt(weighted_distance_sq(ai, pi, aj, pj, zones[l])), zones[l].singular);
    }
  }
}

TEST(Zones, ACapsuleClearOfAFixedDiscIsNeverBelowTheObstacleSingularLevel) {
  const Model model = load_model("moons");
  const std::vector<Zone> zones = make_zones(model, 0.25);
  const Arm ai = make_arm(model, Vec2(0, 0), 0);
  uint64_t rng = 5;
  int near = 0;
  for (double radius : {0.0, 0.5, 1.5, 6.0}) {
    Arm disc = make_arm(model, Vec2::Zero(), 0);
    disc.l1 = disc.l2 = 0;
    disc.fixed_radius = radius;
    for (int k = 0; k < 20000; ++k) {
      disc.base = Vec2(-30 + 60 * unit_uniform(rng), -30 + 60 * unit_uniform(rng));
      const JointPose pi{6.28 * unit_uniform(rng), 6.28 * unit_uniform(rng)};
      for (size_t l = 0; l < zones.size(); ++l) {
        const EnvelopeLayer& layer = model.layers[l];
        const double clear =
            capsule_clearance(layer_capsule(ai, layer, pi), layer_capsule(disc, layer, {}));
        if (clear < 0) continue;
        near += clear < 1.0;
        const double d = obstacle_singular(zones[l], layer, radius);
        EXPECT_GT(d, 0);
        EXPECT_GT(std::sqrt(weighted_distance_sq(ai, pi, disc, JointPose{}, zones[l])), d);
      }
    }
  }
  EXPECT_GT(near, 100);  // the samples came close, where the bound is tight
}

TEST(Zones, AFixedDiscHasTheSameDiscOnEveryLayerAndNoGradient) {
  const Model model = load_model("moons");
  const std::vector<Zone> zones = make_zones(model, 0.25);
  const Arm ai = make_arm(model, Vec2(0, 0), 0.3);
  Arm disc = make_arm(model, Vec2(14, 9), 0);
  disc.l1 = disc.l2 = 0;
  disc.fixed_radius = 1.2;
  for (const EnvelopeLayer& layer : model.layers) {
    const Capsule c = layer_capsule(disc, layer, {1.0, 2.0});
    EXPECT_EQ(c.a, disc.base);
    EXPECT_EQ(c.b, disc.base);
    EXPECT_EQ(c.radius, 1.2);
  }
  const JointPose pi{0.7, 2.1};
  for (const Zone& z : zones) {
    const WeightedDistance w = weighted_distance_with_gradient(ai, pi, disc, {0.4, 1.0}, z);
    EXPECT_NEAR(w.grad[2], 0.0, 1e-12 * std::abs(w.grad[0]) + 1e-15);
    EXPECT_NEAR(w.grad[3], 0.0, 1e-12 * std::abs(w.grad[0]) + 1e-15);
    // The disc's own pose changes nothing.
    EXPECT_EQ(w.x2, weighted_distance_sq(ai, pi, disc, {2.0, -1.0}, z));
    const double h = 1e-6;
    const double fd = (weighted_distance_sq(ai, {pi.alpha + h, pi.beta}, disc, {}, z) -
                       weighted_distance_sq(ai, {pi.alpha - h, pi.beta}, disc, {}, z)) /
                      (2 * h);
    EXPECT_NEAR(w.grad[0], fd, 1e-5 * std::max(1.0, std::abs(fd)));
  }
}

}  // namespace
}  // namespace fibertwin
