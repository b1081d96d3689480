// The timed search (planner/internal/timed_search.h): one positioner's way among neighbours that
// move, collision free by the checker, passing before they arrive and waiting while they pass.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "models/units.h"
#include "planner/check.h"
#include "planner/internal/guard.h"
#include "planner/internal/lattice.h"
#include "planner/internal/timed_search.h"
#include "planner/planner.h"
#include "scenes/scene.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

constexpr double kPitch = 25.2587;
constexpr double kPi = std::numbers::pi;

// The mover (unit 1) folded at its datum, the neighbour (unit 2) a pitch away at `second`.
Scene two_units(const JointPose& second) {
  Layout l;
  l.origin = "test layout";
  l.positioners = {testing::layout_entry(1, {0, 0}), testing::layout_entry(2, {kPitch, 0}, second)};
  return make_scene(load_model("moons"), l, TargetSet{}, "two units");
}

JointPose on_grid(double alpha, double beta) {
  return {quantize_angle(alpha), quantize_angle(beta)};
}

// The neighbour (unit 2) holds `a` until sample `leave`, then moves at full speed to `b` and holds
// there; `samples` in all. The mover (unit 0) holds `mover`.
Trajectory neighbour_moving(const Scene& s, const JointPose& mover, const JointPose& a,
                            const JointPose& b, long leave, long samples, double dt) {
  const Arm& arm = s.arms[1];
  const double time = std::max(std::abs(b.alpha - a.alpha) / arm.alpha.max_speed,
                               std::abs(b.beta - a.beta) / arm.beta.max_speed);
  const long steps = static_cast<long>(std::ceil(time / dt)) + 1;
  Trajectory t;
  t.positioners = 2;
  for (long k = 0; k < samples; ++k) {
    const double f =
        std::clamp(static_cast<double>(k - leave) / static_cast<double>(steps), 0.0, 1.0);
    const JointPose q = k >= leave + steps ? b
                                           : on_grid(a.alpha + f * (b.alpha - a.alpha),
                                                     a.beta + f * (b.beta - a.beta));
    t.times.push_back(static_cast<double>(k) * dt);
    t.alpha.insert(t.alpha.end(), {mover.alpha, q.alpha});
    t.beta.insert(t.beta.end(), {mover.beta, q.beta});
  }
  return t;
}

// `t` with the mover following `path` from sample `start` (holding its last pose after).
Trajectory with_mover(Trajectory t, const StepPath& path, long start) {
  const size_t last = static_cast<size_t>(start) + path.size() - 1;
  while (t.samples() <= last) {
    t.times.push_back(t.times.back() + (t.times[1] - t.times[0]));
    t.alpha.insert(t.alpha.end(), {t.alpha[t.alpha.size() - 2], t.alpha.back()});
    t.beta.insert(t.beta.end(), {t.beta[t.beta.size() - 2], t.beta.back()});
  }
  for (size_t k = static_cast<size_t>(start); k < t.samples(); ++k) {
    const JointPose& q = path[std::min(k - static_cast<size_t>(start), path.size() - 1)];
    t.alpha[k * 2] = q.alpha;
    t.beta[k * 2] = q.beta;
  }
  return t;
}

// Measured (the straight way 132 steps): with the neighbour standing at `block` the search
// around it takes 289 steps.
const JointPose kTo = on_grid(200 * kRadPerDeg, 150 * kRadPerDeg);
const JointPose kBlock = on_grid(210 * kRadPerDeg, 2 * kPi);
// Extended away from the mover, below it: from there to kBlock its arm keeps clear of kTo.
const JointPose kAway = on_grid(265 * kRadPerDeg, 2 * kPi);

long arrival(const StepPath& path, long start) {
  return start + static_cast<long>(path.size()) - 1;
}

void expect_followable(const Scene& s, const Trajectory& t, const StepPath& path, long start,
                       const JointPose& to) {
  EXPECT_EQ(path.back().alpha, to.alpha);
  EXPECT_EQ(path.back().beta, to.beta);
  const CheckResult c = check_trajectory(s, with_mover(t, path, start));
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
  EXPECT_GE(c.min_clearance_mm[0],
            make_problem(s, PlannerParams{}).params.guard_clearance_mm - 1e-4);
}

TEST(TimedSearch, PassesBeforeTheNeighbourArrives) {
  const Scene s = two_units(kAway);
  const Problem p = make_problem(s, PlannerParams{});
  const JointPose from = on_grid(s.start[0].alpha, s.start[0].beta);
  const Trajectory t = neighbour_moving(s, from, kAway, kBlock, 200, 600, p.params.dt_s);
  const auto around = LatticeSearch(p, 0, {from, kBlock}).path(from, kTo, 100000);
  ASSERT_TRUE(around.has_value());
  const JointGrid grid(p, 0);
  const long straight = grid.steps(JointGrid::units(from), JointGrid::units(kTo));
  ASSERT_GT(arrival(*around, 0), straight + 100);
  const auto timed = TimedSearch(p, 0, t).path(from, 0, kTo, 1000, 100000);
  ASSERT_TRUE(timed.has_value());
  // Gone before the neighbour leaves its pose: the straight way, to within a cell's detour.
  EXPECT_LE(arrival(*timed, 0), straight + 4);
  expect_followable(s, t, *timed, 0, kTo);
}

TEST(TimedSearch, WaitsForTheNeighbourToLeave) {
  const Scene s = two_units(kBlock);
  const Problem p = make_problem(s, PlannerParams{});
  const JointPose from = on_grid(s.start[0].alpha, s.start[0].beta);
  const long leave = 150;
  const Trajectory t = neighbour_moving(s, from, kBlock, kAway, leave, 400, p.params.dt_s);
  const auto around = LatticeSearch(p, 0, {from, kBlock}).path(from, kTo, 100000);
  ASSERT_TRUE(around.has_value());
  const auto timed = TimedSearch(p, 0, t).path(from, 0, kTo, 1000, 100000);
  ASSERT_TRUE(timed.has_value());
  // Sooner than the way round it as it stood, later than the straight way started at once.
  const long straight = JointGrid(p, 0).steps(JointGrid::units(from), JointGrid::units(kTo));
  EXPECT_LT(arrival(*timed, 0), arrival(*around, 0));
  EXPECT_GT(arrival(*timed, 0), straight);
  expect_followable(s, t, *timed, 0, kTo);
}

TEST(TimedSearch, NoArrivalWhereTheNeighbourEndsUp) {
  const Scene s = two_units(kAway);
  const Problem p = make_problem(s, PlannerParams{});
  const JointPose from = on_grid(s.start[0].alpha, s.start[0].beta);
  // The neighbour ends with its arm where the mover's goal is.
  const JointPose goal = on_grid(0, 2 * kPi);
  const JointPose into = on_grid(kPi, 2 * kPi);
  ASSERT_LT(pose_clearance(s, 0, goal, 1, into), 0.0);
  const Trajectory t = neighbour_moving(s, from, kAway, into, 100, 500, p.params.dt_s);
  EXPECT_FALSE(TimedSearch(p, 0, t).path(from, 0, goal, 1000, 100000).has_value());
  EXPECT_TRUE(TimedSearch(p, 0, t).safe_intervals(goal).back().last != TimedSearch::kForever);
}

TEST(TimedSearch, ArrivesNoLaterThanAsked) {
  const Scene s = two_units(kAway);
  const Problem p = make_problem(s, PlannerParams{});
  const JointPose from = on_grid(s.start[0].alpha, s.start[0].beta);
  const Trajectory t = neighbour_moving(s, from, kAway, kBlock, 200, 600, p.params.dt_s);
  const long straight = JointGrid(p, 0).steps(JointGrid::units(from), JointGrid::units(kTo));
  EXPECT_FALSE(TimedSearch(p, 0, t).path(from, 0, kTo, straight - 1, 100000).has_value());
  // Held at its start until sample 300: no sooner than the straight way from there.
  const auto late = TimedSearch(p, 0, t).path(from, 300, kTo, 2000, 100000);
  ASSERT_TRUE(late.has_value());
  EXPECT_GE(arrival(*late, 300), 300 + straight);
  expect_followable(s, t, *late, 300, kTo);
}

}  // namespace
}  // namespace fibertwin
