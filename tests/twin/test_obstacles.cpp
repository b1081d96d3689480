// Fixed obstacles (a layout's `obstacle_radius_mm` rows: fiducials, cameras) from the layout
// file through the planner, the checker and the twin.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "models/envelope.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/planner.h"
#include "planner/problem.h"
#include "tests/testing/helpers.h"
#include "twin/twin.h"

namespace fibertwin {
namespace {

LayoutEntry obstacle(int id, Vec2 at, double radius) {
  LayoutEntry e = testing::layout_entry(id, at, std::nullopt, false);
  e.obstacle_radius = radius;
  return e;
}

// One MOONS positioner sent across its patrol disc, and (when `radius` > 0) a disc where its
// obstacle-free move passes.
Scene crossing(double radius, Vec2 at) {
  std::vector<LayoutEntry> units = {testing::layout_entry(1, {0, 0})};
  if (radius > 0) units.push_back(obstacle(50, at, radius));
  return testing::moons_scene(units, {testing::target(1, {-14, 12})});
}

// The clearance between positioner 0 and the obstacle (index 1) at every sample, least.
double least_clearance_to_disc(const Scene& s, const Trajectory& tr) {
  double least = 1e9;
  for (size_t k = 0; k < tr.samples(); ++k)
    for (const EnvelopeLayer& layer : s.model.layers)
      least = std::min(least, capsule_clearance(layer_capsule(s.arms[0], layer, tr.pose(k, 0)),
                                                layer_capsule(s.arms[1], layer, s.start[1])));
  return least;
}

// Where a disc of `radius` overlaps by 0.5 mm the upper capsule of the obstacle-free move at its
// halfway sample, on the side away from the base. (Nearer the base, a disc at that radius walls
// the target in: with MOONS's 360 degrees of alpha, one of the two capsules then crosses it for
// every alpha; a brute-force search of the joint space agrees, and the planner says so.)
Vec2 where_the_free_move_passes(const Scene& free, const Trajectory& tr, double radius) {
  const EnvelopeLayer& upper = free.model.layers.front();
  const Capsule c = layer_capsule(free.arms[0], upper, tr.pose(tr.samples() / 2, 0));
  const Vec2 mid = 0.5 * (c.a + c.b), axis = (c.b - c.a).normalized();
  Vec2 out(-axis.y(), axis.x());
  if ((mid + out - free.arms[0].base).norm() < (mid - out - free.arms[0].base).norm()) out = -out;
  return mid + (c.radius + radius - 0.5) * out;
}

TEST(Obstacles, ThePlannerGoesAroundADiscOnItsWayAndTheCheckerAndTwinSeeIt) {
  const Scene free = crossing(0, {});
  const PlanResult straight = plan(make_problem(free, PlannerParams{}));
  ASSERT_EQ(straight.outcome[0], Outcome::kConverged);
  const double radius = 1.0;
  const Vec2 at = where_the_free_move_passes(free, straight.trajectory, radius);
  const Scene s = crossing(radius, at);
  ASSERT_TRUE(s.arms[1].fixed());
  ASSERT_EQ(s.layout.positioners[1].enabled, false);
  // The obstacle-free move, replayed among the obstacle, hits it: checker and twin both say so.
  Trajectory through = straight.trajectory;
  through.positioners = 2;
  through.alpha.clear();
  through.beta.clear();
  for (size_t k = 0; k < straight.trajectory.samples(); ++k) {
    for (const JointPose& p : {straight.trajectory.pose(k, 0), s.start[1]}) {
      through.alpha.push_back(p.alpha);
      through.beta.push_back(p.beta);
    }
  }
  ASSERT_LT(least_clearance_to_disc(s, through), 0);
  const CheckResult hit = check_trajectory(s, through);
  ASSERT_FALSE(hit.collisions.empty());
  EXPECT_EQ(hit.collisions[0].id_b, 50);
  const ReplayResult twin_hit = replay(s, through, TwinOptions{});
  ASSERT_FALSE(twin_hit.contacts.empty());
  EXPECT_EQ(twin_hit.contacts[0].id_a, 1);
  EXPECT_EQ(twin_hit.contacts[0].id_b, 50);
  // On the 3-D bodies too, between an arm's link and the obstacle.
  TwinOptions bodies;
  bodies.bodies = true;
  const ReplayResult bodies_hit = replay(s, through, bodies);
  ASSERT_FALSE(bodies_hit.contacts.empty());
  EXPECT_EQ(bodies_hit.contacts[0].id_b, 50);
  const std::string links = contact_surfaces(s.model, bodies_hit.contacts[0]);
  EXPECT_EQ(links.substr(links.find('/')), "/obstacle") << links;

  // Planned with the obstacle: it arrives, never closer than the guard clearance, and the
  // obstacle never moves.
  const PlannerParams params;
  const PlanResult around = plan(make_problem(s, params));
  EXPECT_EQ(around.outcome[0], Outcome::kConverged);
  EXPECT_GE(least_clearance_to_disc(s, around.trajectory), params.guard_clearance_mm - 1e-9);
  for (size_t k = 0; k < around.trajectory.samples(); ++k)
    EXPECT_EQ(around.trajectory.pose(k, 1), s.start[1]);
  const CheckResult c = check_trajectory(s, around.trajectory);
  EXPECT_TRUE(c.ok());
  EXPECT_EQ(c.converged, 1);
  const ReplayResult r = replay(s, around.trajectory, TwinOptions{});
  EXPECT_TRUE(r.contacts.empty());
  EXPECT_TRUE(replay(s, around.trajectory, bodies).contacts.empty());
}

TEST(Obstacles, AGoalOnADiscIsNotPlannedIntoIt) {
  // The disc covers the target's final pose in both parities: the target is infeasible, and the
  // positioner never touches the disc.
  const Scene s =
      testing::moons_scene({testing::layout_entry(1, {0, 0}), obstacle(50, {-14, 12}, 2)},
                           {testing::target(1, {-14, 12})});
  const Problem p = make_problem(s, PlannerParams{});
  EXPECT_EQ(p.kind[0], GoalKind::kInfeasible);
  EXPECT_EQ(p.blocked_by[0], 50);
  const PlanResult r = plan(p);
  EXPECT_GE(least_clearance_to_disc(s, r.trajectory), 0.0);
  EXPECT_TRUE(check_trajectory(s, r.trajectory).collisions.empty());
}

TEST(Obstacles, TheLayoutFileCarriesThemAndRefusesWhatCannotBe) {
  const std::string dir = testing::temp_dir();
  const std::string path = dir + "/layout.csv";
  testing::write_text(path,
                      "id,x_mm,y_mm,enabled,obstacle_radius_mm\n"
                      "1,0,0,1,\n"
                      "2,25.2587,0,1,\n"
                      "100001,12.6,14,0,1.25\n");
  const Layout l = read_layout(path);
  ASSERT_EQ(l.positioners.size(), 3u);
  EXPECT_FALSE(l.positioners[0].obstacle_radius);
  ASSERT_TRUE(l.positioners[2].obstacle_radius);
  EXPECT_EQ(*l.positioners[2].obstacle_radius, 1.25);
  EXPECT_FALSE(l.positioners[2].enabled);
  // Written and read back: the same obstacle.
  write_layout(dir + "/again.csv", l);
  const Layout again = read_layout(dir + "/again.csv");
  ASSERT_TRUE(again.positioners[2].obstacle_radius);
  EXPECT_EQ(*again.positioners[2].obstacle_radius, 1.25);
  EXPECT_FALSE(again.positioners[1].obstacle_radius);
  // The pair of the two obstacles' neighbours is planned; a target for the obstacle is refused.
  const Scene s = make_scene(load_model("moons"), l, TargetSet{}, "t");
  EXPECT_TRUE(s.arms[2].fixed());
  EXPECT_EQ(s.arms[2].l1, 0.0);
  TargetSet onto;
  onto.origin = "targets.csv";
  onto.targets = {testing::target(100001, {12.6, 14}, std::nullopt, 2)};
  FIBERTWIN_EXPECT_THROWS_MESSAGE(make_scene(load_model("moons"), l, onto, "t"), InputError,
                                  "targets.csv:2: target for id 100001: a fixed obstacle");
  for (const auto& [row, message] :
       {std::pair{"3,1,1,0,-1\n", "layout.csv:2: column 'obstacle_radius_mm': -1.0000 mm"},
        std::pair{"3,1,1,1,2\n", "layout.csv:2: column 'enabled': a fixed obstacle"},
        std::pair{"3,1,1,0,x\n", "layout.csv:2: column 'obstacle_radius_mm'"}}) {
    testing::write_text(path, std::string("id,x_mm,y_mm,enabled,obstacle_radius_mm\n") + row);
    FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(path), InputError, message);
  }
}

}  // namespace
}  // namespace fibertwin

namespace fibertwin {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180;

// One PFS cobra whose straight way to its target swings the fiber, arm open, through a window
// that a keep-out forbids (the fiber pointing 70-80 degrees with beta below 130): the target
// itself is outside it.
Scene keep_out_scene(bool with_rule) {
  LayoutEntry cobra = testing::layout_entry(1, {0, 0});
  if (with_rule) cobra.keep_out = KeepOut{70 * kDegree, 80 * kDegree, 130 * kDegree};
  Layout l;
  l.origin = "cobra";
  l.positioners = {cobra};
  TargetSet t;
  t.origin = "target";
  t.targets = {testing::target(1, 4.0 * Vec2(std::cos(60 * kDegree), std::sin(60 * kDegree)))};
  return make_scene(load_model("pfs"), l, t, "keep-out");
}

TEST(KeepOut, ThePlannerKeepsOutOfItAndTheCheckerSeesWhoDoesNot) {
  const Scene free = keep_out_scene(false), ruled = keep_out_scene(true);
  ASSERT_TRUE(ruled.arms[0].keep_out.has_value());
  const PlanResult straight = plan(make_problem(free, PlannerParams{}));
  ASSERT_EQ(straight.outcome[0], Outcome::kConverged);
  // The free move enters the keep-out, and check says where.
  bool entered = false;
  for (size_t k = 0; k < straight.trajectory.samples(); ++k)
    entered = entered || in_keep_out(ruled.arms[0], straight.trajectory.pose(k, 0));
  ASSERT_TRUE(entered);
  const CheckResult bad = check_trajectory(ruled, straight.trajectory);
  ASSERT_FALSE(bad.violations.empty());
  EXPECT_EQ(bad.violations[0].what, "keep-out");
  EXPECT_EQ(bad.violations[0].id, 1);
  // Planned with the rule: it arrives and never enters, at the samples or between them.
  const PlanResult around = plan(make_problem(ruled, PlannerParams{}));
  EXPECT_EQ(around.outcome[0], Outcome::kConverged);
  for (size_t k = 1; k < around.trajectory.samples(); ++k) {
    const JointPose a = around.trajectory.pose(k - 1, 0), b = around.trajectory.pose(k, 0);
    for (int m = 0; m <= 50; ++m) {
      const double t = m / 50.0;
      ASSERT_FALSE(in_keep_out(ruled.arms[0],
                               {a.alpha + t * (b.alpha - a.alpha), a.beta + t * (b.beta - a.beta)}))
          << "sample " << k;
    }
  }
  EXPECT_TRUE(check_trajectory(ruled, around.trajectory).ok());
}

TEST(KeepOut, TheRuleIsTheArmOrTheFiberInTheWindowWithTheArmOpen) {
  Arm arm = make_arm(load_model("pfs"), Vec2(1, 2), 0);
  arm.keep_out = KeepOut{350 * kDegree, 20 * kDegree, 120 * kDegree};  // wraps through 0
  // The alpha arm at 10 degrees, open (beta 90): inside; folded (beta 150): outside.
  EXPECT_TRUE(in_keep_out(arm, {10 * kDegree, 90 * kDegree}));
  EXPECT_FALSE(in_keep_out(arm, {10 * kDegree, 150 * kDegree}));
  EXPECT_TRUE(in_keep_out(arm, {-5 * kDegree, 90 * kDegree}));  // 355: across the wrap
  // The fiber points at alpha + beta / 2 (equal links): at 290 + 50 = 340 outside; at
  // 330 + 30 = 0 inside, though the arm (330) is not.
  EXPECT_FALSE(in_keep_out(arm, {290 * kDegree, 100 * kDegree}));
  EXPECT_TRUE(in_keep_out(arm, {330 * kDegree, 60 * kDegree}));
  // A move whose ends are outside but which crosses the window open is refused.
  EXPECT_FALSE(keep_out_clear(arm, {-60 * kDegree, 90 * kDegree}, {60 * kDegree, 90 * kDegree}));
  EXPECT_TRUE(keep_out_clear(arm, {-60 * kDegree, 130 * kDegree}, {60 * kDegree, 130 * kDegree}));
  // From inside (a measured pose), folding out is allowed and opening further is not.
  EXPECT_TRUE(keep_out_clear(arm, {10 * kDegree, 90 * kDegree}, {10 * kDegree, 150 * kDegree}));
  EXPECT_FALSE(keep_out_clear(arm, {10 * kDegree, 90 * kDegree}, {10 * kDegree, 80 * kDegree}));
  // A unit without a rule is never in one.
  Arm plain = make_arm(load_model("pfs"), Vec2(1, 2), 0);
  EXPECT_FALSE(in_keep_out(plain, {10 * kDegree, 90 * kDegree}));
}

TEST(KeepOut, TheLayoutFileCarriesItAllThreeOrNone) {
  const std::string dir = testing::temp_dir();
  const std::string path = dir + "/layout.csv";
  testing::write_text(path,
                      "id,x_mm,y_mm,keep_out_from_deg,keep_out_to_deg,keep_out_beta_min_deg\n"
                      "1,0,0,353.78,22.21,52\n"
                      "2,8,0,,,\n");
  const Layout l = read_layout(path);
  ASSERT_TRUE(l.positioners[0].keep_out);
  EXPECT_NEAR(l.positioners[0].keep_out->from, 353.78 * kDegree, 1e-12);
  EXPECT_NEAR(l.positioners[0].keep_out->beta_min, 52 * kDegree, 1e-12);
  EXPECT_FALSE(l.positioners[1].keep_out);
  write_layout(dir + "/again.csv", l);
  const Layout again = read_layout(dir + "/again.csv");
  ASSERT_TRUE(again.positioners[0].keep_out);
  EXPECT_NEAR(again.positioners[0].keep_out->to, 22.21 * kDegree, 1e-9);
  EXPECT_FALSE(again.positioners[1].keep_out);
  testing::write_text(path,
                      "id,x_mm,y_mm,keep_out_from_deg,keep_out_to_deg,keep_out_beta_min_deg\n"
                      "1,0,0,353.78,,52\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(path), InputError,
                                  "layout.csv:2: columns 'keep_out_*'");
  testing::write_text(path, "id,x_mm,y_mm,keep_out_from_deg\n1,0,0,3\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_layout(path), InputError, "layout.csv:1: give all three");
}

}  // namespace
}  // namespace fibertwin
