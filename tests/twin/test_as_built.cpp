// The twin on units as built (twin/twin.h replay with a Build) and the Monte Carlo over builds
// (twin/monte_carlo.h): a build's errors change contacts as the geometry says they must.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/units.h"
#include "planner/planner.h"
#include "scenes/validate.h"
#include "tests/testing/helpers.h"
#include "twin/monte_carlo.h"
#include "twin/twin.h"

namespace fibertwin {
namespace {

constexpr double kDeg = kRadPerDeg;

Scene pair_scene() {
  return testing::moons_scene(
      {testing::layout_entry(1, Vec2(0, 0), std::nullopt, true, 0, 1),
       testing::layout_entry(2, Vec2(25.2587, 0), std::nullopt, true, 0, 2)});
}

// Extended (beta at its 360 deg stop: MOONS's beta range is [30, 360] deg).
constexpr double kExtended = 2 * std::numbers::pi;

// Unit 1, extended, turns from alpha 0 down to `alpha_end`; unit 2 holds its datum.
Trajectory approach(double alpha_end) {
  Trajectory tr;
  tr.positioners = 2;
  const int steps = 40;
  for (int k = 0; k <= steps + 10; ++k) {
    const double f = std::min(1.0, static_cast<double>(k) / steps);
    tr.times.push_back(0.05 * k);
    tr.alpha.push_back(quantize_angle(f * alpha_end));
    tr.beta.push_back(kExtended);
    tr.alpha.push_back(90 * kDeg);
    tr.beta.push_back(180 * kDeg);
  }
  return tr;
}

// The alpha of unit 1 at which the pair's clearance is `clearance` (bisection).
double alpha_at_clearance(const Scene& s, double clearance) {
  double lo = -40 * kDeg, hi = 0;  // lo: overlapping, hi: 1 mm apart
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (pose_clearance(s, 0, {mid, kExtended}, 1, {90 * kDeg, 180 * kDeg}) < clearance ? lo : hi) =
        mid;
  }
  return quantize_angle(hi);
}

TEST(TwinAsBuilt, ANominalBuildIsThePlainReplay) {
  const Scene s = pair_scene();
  const Trajectory tr = approach(alpha_at_clearance(s, 0.05));
  const ReplayResult plain = replay(s, tr, TwinOptions{});
  const ReplayResult built = replay(s, tr, TwinOptions{}, nominal_build(s));
  ASSERT_EQ(plain.final_pose.size(), built.final_pose.size());
  for (size_t i = 0; i < 2; ++i) EXPECT_EQ(plain.final_pose[i], built.final_pose[i]);
  EXPECT_EQ(plain.contacts.size(), built.contacts.size());
  EXPECT_EQ(plain.near_contacts.size(), built.near_contacts.size());
  EXPECT_EQ(plain.max_tracking_error_rad, built.max_tracking_error_rad);
  EXPECT_TRUE(built.margins.empty());
  EXPECT_TRUE(built.fiber_offset_mm.empty());
}

TEST(TwinAsBuilt, AZeroErrorTowardsANeighbourTurnsANearMissIntoAContact) {
  const Scene s = pair_scene();
  const double alpha_end = alpha_at_clearance(s, 0.05);
  const Trajectory tr = approach(alpha_end);
  ASSERT_TRUE(replay(s, tr, TwinOptions{}).clean());
  int touched = 0;
  for (const double offset_deg : {-0.5, 0.5}) {
    Build b = nominal_build(s);
    b.units[0].alpha_offset = offset_deg * kDeg;
    // The geometry's answer: the built pose at the end, the reference envelope.
    const double expected = pose_clearance(s, 0, {alpha_end + offset_deg * kDeg, kExtended}, 1,
                                           {90 * kDeg, 180 * kDeg});
    const ReplayResult r = replay(s, tr, TwinOptions{}, b);
    EXPECT_EQ(!r.contacts.empty(), expected < 0) << offset_deg << " deg: " << expected << " mm";
    touched += !r.contacts.empty();
    EXPECT_TRUE(r.followed()) << "a zero error is not a following fault";
    ASSERT_EQ(r.margins.size(), 1u);
    const PairMargin& m = r.margins[0];
    EXPECT_EQ(m.id_a, 1);
    EXPECT_EQ(m.id_b, 2);
    EXPECT_NEAR(m.planned_min_clearance_mm, 0.05, 1e-4);
    EXPECT_NEAR(m.min_clearance_mm, expected, 2e-3);
    EXPECT_NEAR(m.max_loss_mm, std::max(0.0, 0.05 - expected), 2e-3);
    // Half a degree at the 25 mm lever of an extended arm.
    ASSERT_EQ(r.fiber_offset_mm.size(), 2u);
    EXPECT_NEAR(r.fiber_offset_mm[0], 25 * 0.5 * kDeg, 1e-3);
    EXPECT_NEAR(r.fiber_offset_mm[1], 0, 1e-6);
  }
  EXPECT_EQ(touched, 1) << "one way the error closes the gap, the other way it opens it";
}

TEST(TwinAsBuilt, BacklashLeavesAReversedJointHalfItsPlayBehind) {
  const Scene s = pair_scene();
  // Unit 1's alpha goes 0 -> -20 deg and back to -10 deg: the play is taken up on the way out,
  // and the return leaves the output half the play short of the command.
  Trajectory tr;
  tr.positioners = 2;
  for (int k = 0; k <= 60; ++k) {
    const double a = k <= 20 ? -1.0 * k : k <= 30 ? -20.0 + (k - 20) : -10.0;
    tr.times.push_back(0.1 * k);
    tr.alpha.push_back(quantize_angle(a * kDeg));
    tr.beta.push_back(180 * kDeg);
    tr.alpha.push_back(90 * kDeg);
    tr.beta.push_back(180 * kDeg);
  }
  Build b = nominal_build(s);
  b.units[0].alpha_backlash = 0.4 * kDeg;
  const ReplayResult r = replay(s, tr, TwinOptions{}, b);
  EXPECT_NEAR(r.final_pose[0].alpha, -10 * kDeg - 0.2 * kDeg, 1e-5);
  EXPECT_TRUE(r.followed());
  // Folded (beta 180), the fiber is 9 mm from the base.
  EXPECT_NEAR(r.fiber_offset_mm[0], 9 * 0.2 * kDeg, 1e-4);
}

struct Field {
  Scene scene;
  Trajectory plan;
};

const Field& small_field() {
  static const Field f = [] {
    Field x{testing::hex_scene(19, 3), {}};
    x.plan = plan(make_problem(x.scene, PlannerParams{})).trajectory;
    return x;
  }();
  return f;
}

TEST(TwinMonteCarlo, TheSameForAnyThreadCount) {
  const Field& f = small_field();
  BuildSpread spread = *f.scene.model.as_built;
  spread.alpha_offset_sd = 0.3 * kDeg;  // enough that some trials touch
  TrialOptions o;
  o.trials = 6;
  o.seed = 5;
  o.threads = 1;
  const MonteCarloResult one =
      run_trials(f.scene, f.plan, TwinOptions{}, nominal_build(f.scene), spread, o);
  o.threads = 2;
  const MonteCarloResult two =
      run_trials(f.scene, f.plan, TwinOptions{}, nominal_build(f.scene), spread, o);
  ASSERT_EQ(one.trials.size(), 6u);
  ASSERT_EQ(two.trials.size(), 6u);
  for (size_t t = 0; t < 6; ++t) {
    EXPECT_EQ(one.trials[t].trial, static_cast<long>(t));
    EXPECT_EQ(one.trials[t].contacts, two.trials[t].contacts);
    EXPECT_EQ(one.trials[t].min_clearance_mm, two.trials[t].min_clearance_mm);
    EXPECT_EQ(one.trials[t].max_loss_mm, two.trials[t].max_loss_mm);
    EXPECT_EQ(one.trials[t].max_fiber_offset_mm, two.trials[t].max_fiber_offset_mm);
    // The recommendation covers every trial's loss.
    EXPECT_GE(one.recommended_clearance_mm, one.trials[t].max_loss_mm);
  }
  ASSERT_EQ(one.pairs.size(), two.pairs.size());
  for (size_t p = 0; p < one.pairs.size(); ++p) {
    EXPECT_EQ(one.pairs[p].id_a, two.pairs[p].id_a);
    EXPECT_EQ(one.pairs[p].trials_in_contact, two.pairs[p].trials_in_contact);
  }
  EXPECT_EQ(one.recommended_clearance_mm, two.recommended_clearance_mm);
  EXPECT_GT(one.recommended_clearance_mm, 0);
}

TEST(TwinMonteCarlo, CountsTheTrialsAPairTouches) {
  const Scene s = pair_scene();
  const Trajectory tr = approach(alpha_at_clearance(s, 0.05));
  BuildSpread spread;
  spread.alpha_offset_sd = 0.3 * kDeg;  // 0.05 mm is 0.12 deg of alpha at this lever
  TrialOptions o;
  o.trials = 40;
  const MonteCarloResult mc = run_trials(s, tr, TwinOptions{}, nominal_build(s), spread, o);
  // Each trial's contact as its build's geometry says: unit 1 turned by its drawn zero error.
  long expected = 0;
  for (long t = 0; t < 40; ++t) {
    const Build b = sample_build(s, nominal_build(s), spread, o.seed, t);
    const JointPose end = tr.pose(tr.samples() - 1, 0);
    expected += pose_clearance(s, 0, {end.alpha + b.units[0].alpha_offset, kExtended}, 1,
                               {90 * kDeg + b.units[1].alpha_offset, 180 * kDeg}) < 0;
  }
  EXPECT_GT(expected, 0);
  EXPECT_LT(expected, 40);
  EXPECT_EQ(mc.trials_in_contact, expected);
  ASSERT_FALSE(mc.pairs.empty());
  EXPECT_EQ(mc.pairs[0].id_a, 1);
  EXPECT_EQ(mc.pairs[0].id_b, 2);
  EXPECT_EQ(mc.pairs[0].trials_in_contact, expected);
  EXPECT_DOUBLE_EQ(mc.pairs[0].contact_probability, static_cast<double>(expected) / 40.0);
  EXPECT_LT(mc.pairs[0].min_clearance_mm, 0);
  EXPECT_GT(mc.recommended_clearance_mm, 0.05);
}

TEST(TwinMonteCarlo, NoSpreadNoLoss) {
  const Field& f = small_field();
  TrialOptions o;
  o.trials = 2;
  const MonteCarloResult mc =
      run_trials(f.scene, f.plan, TwinOptions{}, nominal_build(f.scene), BuildSpread{}, o);
  EXPECT_EQ(mc.trials_in_contact, 0);
  EXPECT_EQ(mc.recommended_clearance_mm, 0);
  for (const TrialOutcome& t : mc.trials) EXPECT_EQ(t.max_fiber_offset_mm, 0);
}

}  // namespace
}  // namespace fibertwin
