// Decollision (issue 12 item 5): separating starts whose envelopes overlap, and the checker's
// separating mode that verifies such a move.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "models/random.h"
#include "models/units.h"
#include "planner/check.h"
#include "planner/decollide.h"
#include "scenes/generate.h"
#include "scenes/neighbours.h"
#include "scenes/validate.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::layout_entry;
using testing::moons_scene;

constexpr double kDeg = kRadPerDeg;

// `n` MOONS units on the hex grid, each started at a random pose within its joint ranges (as
// after a power cut in the middle of moves nobody planned): some pairs overlap.
Scene scrambled(int n, uint64_t seed) {
  const Layout hex = hex_layout(n, load_model("moons").pitch_mm);
  std::vector<LayoutEntry> units;
  uint64_t state = seed;
  for (const LayoutEntry& e : hex.positioners) {
    const double alpha = (-90 + 360 * unit_uniform(state)) * kDeg;
    const double beta = (30 + 330 * unit_uniform(state)) * kDeg;
    units.push_back(layout_entry(e.id, e.base, JointPose{alpha, beta}));
  }
  return moons_scene(units);
}

Scene with_start(const Scene& s, const std::vector<JointPose>& poses) {
  std::vector<LayoutEntry> units = s.layout.positioners;
  for (size_t i = 0; i < units.size(); ++i) units[i].start = poses[i];
  return moons_scene(units);
}

TEST(Decollide, GeneratedOverlappingStartsComeApartAndTheCheckerAgrees) {
  int touching = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    const Scene s = scrambled(91, seed);
    const DecollideResult r = decollide(s, PlannerParams{});
    touching += static_cast<int>(r.touching.size());
    EXPECT_EQ(r.touching.size(), start_collisions(s).size()) << "seed " << seed;
    EXPECT_TRUE(r.separated()) << "seed " << seed << ": " << r.remaining.size() << " left";
    // As a separating move it is clean; as an ordinary move its start collides.
    const CheckResult separating =
        check_trajectory(s, r.trajectory, 1, false, CheckGoal::kTargets, true);
    EXPECT_TRUE(separating.ok()) << "seed " << seed << ": " << separating.collisions.size()
                                 << " collisions, " << separating.violations.size()
                                 << " violations";
    if (!r.touching.empty()) {
      EXPECT_FALSE(check_trajectory(s, r.trajectory).collisions.empty());
    }
    // A plan can start from where it leaves them, and the movers are clear by the guard's margin.
    const Scene after = with_start(s, r.end);
    EXPECT_TRUE(start_collisions(after).empty()) << "seed " << seed;
    for (const auto& p : r.touching)
      EXPECT_GE(p.final_clearance_mm, PlannerParams{}.guard_clearance_mm) << "seed " << seed;
    // Only units that touched moved.
    for (const auto& m : r.moved) {
      const bool touched = std::any_of(r.touching.begin(), r.touching.end(), [&](const auto& p) {
        return p.id_a == m.id || p.id_b == m.id;
      });
      EXPECT_TRUE(touched) << "unit " << m.id << " moved without touching anyone";
    }
  }
  EXPECT_GT(touching, 4) << "the scrambled fields should overlap";
}

// Unit 2 extended towards unit 1 (beta 360 in MOONS's fibertwin angles), unit 1 extended and
// turned from alpha 60 deg towards it, 0.1 deg at a time, until they overlap by `depth` mm. The
// alpha reached, in degrees, into `alpha_deg`.
Scene touching_pair(double depth, double& alpha_deg) {
  const double pitch = load_model("moons").pitch_mm;
  std::vector<LayoutEntry> units{
      layout_entry(1, Vec2(0, 0), JointPose{60 * kDeg, 360 * kDeg}),
      layout_entry(2, Vec2(pitch, 0), JointPose{180 * kDeg, 360 * kDeg})};
  Scene s = moons_scene(units);
  for (alpha_deg = 60; alpha_deg > 0; alpha_deg -= 0.1)
    if (pose_clearance(s, 0, JointPose{alpha_deg * kDeg, 360 * kDeg}, 1, s.start[1]) < -depth)
      break;
  units[0].start = JointPose{alpha_deg * kDeg, 360 * kDeg};
  return moons_scene(units);
}

TEST(Decollide, ASlightOverlapIsUndoneByASmallMoveOfOneUnit) {
  double alpha = 0;
  const Scene s = touching_pair(0.05, alpha);
  ASSERT_LT(pose_clearance(s, 0, s.start[0], 1, s.start[1]), -0.05);
  const DecollideResult r = decollide(s, PlannerParams{});
  ASSERT_TRUE(r.separated());
  ASSERT_EQ(r.moved.size(), 1u);
  EXPECT_LE(std::abs(r.moved[0].alpha_deg) + std::abs(r.moved[0].beta_deg), 3.0)
      << "alpha " << r.moved[0].alpha_deg << ", beta " << r.moved[0].beta_deg;
  EXPECT_LE(r.trajectory.times.back(), 0.5);
  EXPECT_TRUE(check_trajectory(s, r.trajectory, 1, false, CheckGoal::kTargets, true).ok());
}

TEST(Decollide, DisabledUnitsThatOverlapAreReportedNotMoved) {
  const Scene base = scrambled(91, 2);
  const auto pairs = start_collisions(base);
  ASSERT_FALSE(pairs.empty());
  std::vector<LayoutEntry> units = base.layout.positioners;
  units[pairs[0].first].enabled = false;
  units[pairs[0].second].enabled = false;
  const Scene s = moons_scene(units);
  const DecollideResult r = decollide(s, PlannerParams{});
  EXPECT_FALSE(r.separated());
  const int a = s.layout.positioners[pairs[0].first].id,
            b = s.layout.positioners[pairs[0].second].id;
  ASSERT_EQ(r.remaining.size(), 1u);
  EXPECT_EQ(r.remaining[0].id_a, std::min(a, b));
  EXPECT_EQ(r.remaining[0].id_b, std::max(a, b));
  for (const auto& m : r.moved) EXPECT_TRUE(m.id != a && m.id != b);
  const CheckResult c = check_trajectory(s, r.trajectory, 1, false, CheckGoal::kTargets, true);
  ASSERT_FALSE(c.ok());
  EXPECT_TRUE(std::any_of(c.violations.begin(), c.violations.end(), [](const auto& v) {
    return v.what.find("still touching") != std::string::npos;
  }));
}

// Two units touching at the start; unit 1's alpha follows `alphas` (deg), one sample each.
Trajectory two_unit_move(const Scene& s, const std::vector<double>& alphas) {
  Trajectory t;
  t.positioners = 2;
  for (size_t k = 0; k < alphas.size(); ++k) {
    t.times.push_back(0.05 * static_cast<double>(k));
    t.alpha.push_back(alphas[k] * kDeg);
    t.alpha.push_back(s.start[1].alpha);
    t.beta.push_back(s.start[0].beta);
    t.beta.push_back(s.start[1].beta);
  }
  return t;
}

TEST(CheckSeparating, AnOverlapMayOnlyComeApart) {
  double a = 0;
  const Scene s = touching_pair(0.3, a);
  ASSERT_LT(pose_clearance(s, 0, s.start[0], 1, s.start[1]), -0.3);
  auto check = [&](const std::vector<double>& alphas) {
    return check_trajectory(s, two_unit_move(s, alphas), 1, false, CheckGoal::kTargets, true);
  };
  // Away, at a positioner's pace: apart, clean.
  std::vector<double> away{a};
  for (int k = 1; k <= 20; ++k) away.push_back(a + 0.8 * k);
  const CheckResult ok = check(away);
  EXPECT_TRUE(ok.collisions.empty() && ok.violations.empty());
  // Deeper first: a collision.
  EXPECT_FALSE(check({a, a - 0.8, a - 1.6, a}).collisions.empty());
  // Apart, then back into contact: a collision.
  std::vector<double> back = away;
  for (int k = 19; k >= 0; --k) back.push_back(a + 0.8 * k);
  EXPECT_FALSE(check(back).collisions.empty());
  // Never apart: a violation.
  const CheckResult stays = check({a, a, a});
  EXPECT_TRUE(stays.collisions.empty());
  EXPECT_FALSE(stays.violations.empty());
}

}  // namespace
}  // namespace fibertwin
