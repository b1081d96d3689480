// The greedy way back (planner/internal/greedy.h): kaiju's stepping, collision free by
// construction and deterministic.
#include <gtest/gtest.h>

#include <cmath>

#include "models/units.h"
#include "planner/check.h"
#include "planner/internal/greedy.h"
#include "planner/internal/reverse.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

PlanResult plan_with(const Scene& s, bool greedy, int threads = 1) {
  PlannerParams params;
  params.reverse_greedy = greedy;
  params.finish = false;  // the descents alone
  params.compact = false;
  params.threads = threads;
  return plan(make_problem(s, params));
}

std::vector<JointPose> on_grid(const std::vector<JointPose>& poses) {
  std::vector<JointPose> out;
  for (const JointPose& q : poses) out.push_back({quantize_angle(q.alpha), quantize_angle(q.beta)});
  return out;
}

TEST(Greedy, OneAloneGoesStraightForItsGoalAtFullSpeed) {
  const Scene s =
      testing::moons_scene({testing::layout_entry(1, {0, 0})}, {testing::target(1, {12.0, 9.0})});
  const Problem p = make_problem(s, PlannerParams{});
  const std::vector<JointPose> from = on_grid(s.start);
  const Descent d = descend_greedy(p, from, 10000);
  ASSERT_TRUE(d.all_home) << d.stop_reason;
  const Arm& arm = s.arms[0];
  const double dt = p.params.dt_s;
  const auto steps = [&](double from_angle, double to_angle, const JointLimits& l) {
    return static_cast<size_t>(
        std::ceil(std::abs(to_angle - from_angle) / (l.max_speed * dt * (1 - 1e-9))));
  };
  const size_t expected = std::max(steps(from[0].alpha, p.goal[0].alpha, arm.alpha),
                                   steps(from[0].beta, p.goal[0].beta, arm.beta));
  EXPECT_EQ(d.trajectory.samples(), expected + 1);
  EXPECT_EQ(d.trajectory.pose(d.trajectory.samples() - 1, 0), p.goal[0]);
}

TEST(Greedy, EveryoneAlreadyHomeHolds) {
  const Scene s = testing::hex_scene(19, 3);
  const Problem p = make_problem(s, PlannerParams{});
  const Descent d = descend_greedy(p, p.goal, 100);
  EXPECT_TRUE(d.all_home);
  EXPECT_EQ(d.steps, 0);
  EXPECT_EQ(d.trajectory.samples(), 1u);
}

// A random field of `n` positioners on SDSS-V's geometry as kaiju plans it.
Scene sdssv_scene(int n, uint64_t seed) {
  const Model model =
      load_model(std::string(FIBERTWIN_SOURCE_DIR) + "/models/examples/sdssv-kaiju.json");
  const Layout layout = hex_layout(n, model.pitch_mm);
  FieldOptions field;
  field.seed = seed;
  return make_scene(model, layout, random_field(model, layout, field), "sdssv");
}

// The way back from the targets of `s` to its start: its problem and scene.
std::unique_ptr<Reversed> way_back_problem(const Problem& p, const std::vector<JointPose>& start) {
  return reversed_problem(p, p.goal, start, std::vector<uint8_t>(p.size(), 0));
}

long two_bounds(const Problem& p) {
  return static_cast<long>(std::ceil(2 * p.lower_bound_s / p.params.dt_s));
}

TEST(Greedy, WayBackOnAHundredSmallFieldsIsCollisionFreeWithinTheLimits) {
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    const Scene s = testing::hex_scene(19, seed);
    const Problem p = make_problem(s, PlannerParams{});
    const auto back = way_back_problem(p, on_grid(s.start));
    const Descent d = descend_greedy(back->problem, p.goal, two_bounds(p));
    const CheckResult c = check_trajectory(back->scene, d.trajectory);
    EXPECT_TRUE(c.ok()) << "seed " << seed << ": " << c.collisions.size() << " collisions, "
                        << c.violations.size() << " violations";
    for (double least : d.min_clearance_mm) EXPECT_GE(least, p.params.guard_clearance_mm);
  }
}

TEST(Greedy, OnSdssvGeometryTheFirstWayBackLeavesFewerShortThanTheDnf) {
  size_t dnf = 0, greedy = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const Scene s = sdssv_scene(127, seed);
    const Problem p = make_problem(s, PlannerParams{});
    const std::vector<JointPose> start = on_grid(s.start);
    const auto back = way_back_problem(p, start);
    const long steps = two_bounds(p);
    const auto short_of = [&](const Descent& d) {
      size_t count = 0;
      for (size_t i = 0; i < p.size(); ++i)
        count += d.trajectory.pose(d.trajectory.samples() - 1, i) != start[i];
      return count;
    };
    dnf += short_of(descend(back->problem, p.goal, steps));
    const Descent d = descend_greedy(back->problem, p.goal, steps);
    greedy += short_of(d);
    EXPECT_TRUE(check_trajectory(back->scene, d.trajectory).ok()) << "seed " << seed;
  }
  // Measured: 217 of 1270 short by the DNF, 77 by the greedy descent.
  EXPECT_LT(2 * greedy, dnf) << "greedy " << greedy << ", dnf " << dnf;
}

TEST(Greedy, SameMoveForAnyThreadCount) {
  const Scene s = sdssv_scene(61, 2);
  const PlanResult one = plan_with(s, true, 1), two = plan_with(s, true, 2);
  ASSERT_GT(one.trajectory.samples(), 1u);
  EXPECT_EQ(one.trajectory.times, two.trajectory.times);
  EXPECT_EQ(one.trajectory.alpha, two.trajectory.alpha);
  EXPECT_EQ(one.trajectory.beta, two.trajectory.beta);
}

}  // namespace
}  // namespace fibertwin
