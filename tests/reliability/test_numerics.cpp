// Numerical safety (issue 6 point 3): scenes built for degenerate math, each either planned with
// finite outputs and no collision, or refused with a clean InputError; never a NaN.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "models/error.h"
#include "planner/check.h"
#include "planner/planner.h"
#include "planner/report.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

nlohmann::json builtin_json(const std::string& name) {
  std::ifstream in(std::string(FIBERTWIN_SOURCE_DIR) + "/models/builtin/" + name + ".json");
  nlohmann::json j;
  in >> j;
  return j;
}

// Plans and checks: finite trajectory, no collision, a report without non-finite numbers.
void expect_finite_plan(const Scene& scene) {
  PlannerParams params;
  params.max_time_s = 10;
  const Problem problem = make_problem(scene, params);
  const PlanResult r = plan(problem);
  for (size_t k = 0; k < r.trajectory.alpha.size(); ++k) {
    ASSERT_TRUE(std::isfinite(r.trajectory.alpha[k])) << k;
    ASSERT_TRUE(std::isfinite(r.trajectory.beta[k])) << k;
  }
  const CheckResult c = check_trajectory(scene, r.trajectory);
  EXPECT_TRUE(c.collisions.empty());
  for (double v : c.min_clearance_mm) EXPECT_TRUE(std::isfinite(v));
  const std::string report = plan_report_json(problem, r);
  EXPECT_EQ(report.find("nan"), std::string::npos);
  EXPECT_EQ(report.find("inf\""), std::string::npos);
  EXPECT_TRUE(nlohmann::json::accept(report));
}

Layout two_units(double pitch) {
  Layout l;
  l.origin = "two";
  for (int id : {1, 2}) {
    LayoutEntry e;
    e.id = id;
    e.base = Vec2(id == 1 ? 0.0 : pitch, 0);
    e.line = id + 1;
    l.positioners.push_back(e);
  }
  return l;
}

TEST(Numerics, EqualArmsTargetOnTheBaseAndOnTheOuterBoundary) {
  // DESI: l1 == l2, so the fiber can sit exactly on its base (r = 0, beta = 180: atan2(0, 0)).
  const Model desi = load_model("desi");
  ASSERT_EQ(desi.alpha_length_mm, desi.beta_length_mm);
  TargetSet t;
  t.origin = "targets";
  t.targets.push_back({1, Vec2(0, 0), {}, 0, 2});
  t.targets.push_back(
      {2, Vec2(desi.pitch_mm + desi.patrol_outer_mm(), 0), {}, 0, 3});  // r = l1 + l2 exactly
  expect_finite_plan(make_scene(desi, two_units(desi.pitch_mm), t));
}

TEST(Numerics, TargetsExactlyOnTheMoonsPatrolBoundaries) {
  const Model moons = load_model("moons");
  for (double r : {moons.patrol_inner_mm(), moons.patrol_outer_mm()}) {
    TargetSet t;
    t.origin = "targets";
    t.targets.push_back({1, Vec2(-r, 0), Parity::kR, 0, 2});
    t.targets.push_back({2, Vec2(moons.pitch_mm, r), Parity::kL, 0, 3});
    SCOPED_TRACE(r);
    expect_finite_plan(make_scene(moons, two_units(moons.pitch_mm), t));
  }
}

TEST(Numerics, ZeroLengthCapsulesAndArmsAreFiniteOrRefused) {
  // An envelope capsule of zero length (a disc), and an alpha arm of zero length: either the
  // model loader refuses them, or the plan is finite.
  for (const char* edit : {"capsule", "alpha", "radius"}) {
    nlohmann::json m = builtin_json("moons");
    if (std::string(edit) == "capsule")
      m["envelope"][0]["s0_mm"]["value"] = m["envelope"][0]["s1_mm"]["value"];
    if (std::string(edit) == "alpha") m["alpha_length_mm"]["value"] = 0.0;
    if (std::string(edit) == "radius") m["envelope"][1]["radius_mm"]["value"] = 0.0;
    SCOPED_TRACE(edit);
    try {
      const Model model = parse_model(m.dump(), edit);
      TargetSet t;
      t.origin = "targets";
      const double r = 0.5 * (model.patrol_inner_mm() + model.patrol_outer_mm());
      t.targets.push_back({1, Vec2(r, 0), {}, 0, 2});
      t.targets.push_back({2, Vec2(model.pitch_mm - r, 0.1), {}, 0, 3});
      expect_finite_plan(make_scene(model, two_units(model.pitch_mm), t));
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(":"), std::string::npos) << e.what();
    }
  }
}

TEST(Numerics, StartPoseOnTheHardStopsAndCoincidentTargets) {
  // Start on both hard stops at once, target exactly where the fiber already is (zero-length
  // move: the attraction's direction is 0/0).
  const Model moons = load_model("moons");
  Layout l = two_units(moons.pitch_mm);
  l.positioners[0].start = JointPose{moons.alpha.max, moons.beta.min};
  const Arm arm = make_arm(moons, l.positioners[1].base, 0);
  const Vec2 here = fiber_position(arm, JointPose{moons.alpha.datum, moons.beta.datum});
  TargetSet t;
  t.origin = "targets";
  t.targets.push_back({2, here, {}, 0, 2});
  try {
    expect_finite_plan(make_scene(moons, l, t));
  } catch (const InputError& e) {
    SUCCEED() << e.what();
  }
}

}  // namespace
}  // namespace fibertwin
