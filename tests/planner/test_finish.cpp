// The finishing searches (planner/internal/finish.h, lattice.h): what the descents leave short is
// brought home by searches in each positioner's own joint space, collision free.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "models/units.h"
#include "planner/check.h"
#include "planner/internal/finish.h"
#include "planner/internal/fold_through.h"
#include "planner/internal/guard.h"
#include "planner/internal/lattice.h"
#include "planner/internal/pair_search.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "scenes/scene.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

constexpr double kPitch = 25.2587;

int converged(const PlanResult& r) {
  int c = 0;
  for (Outcome o : r.outcome) c += o == Outcome::kConverged;
  return c;
}

int sent(const Problem& p) {
  int c = 0;
  for (GoalKind k : p.kind) c += k == GoalKind::kTarget;
  return c;
}

PlanResult forward_plan(const Scene& s, bool finish, int threads = 1, bool async = false) {
  PlannerParams params;
  params.reverse = false;
  params.finish = finish;
  params.threads = threads;
  params.async_guard = async;
  return plan(make_problem(s, params));
}

Scene two_units(JointPose second) {
  Layout l;
  l.origin = "test layout";
  l.positioners = {testing::layout_entry(1, {0, 0}),
                   testing::layout_entry(2, {kPitch, 0}, second, false)};
  return make_scene(load_model("moons"), l, TargetSet{}, "two units");
}

TEST(Lattice, APathAroundAFixedNeighbourKeepsTheLimitsAndTheClearance) {
  // The neighbour's arm reaches towards the mover: the mover turns its arm round it to point at
  // the neighbour's base side, a quarter turn away.
  const Scene s = two_units(JointPose{std::numbers::pi, 0.5 * std::numbers::pi});
  const Problem p = make_problem(s, PlannerParams{});
  const JointPose from{quantize_angle(s.start[0].alpha), quantize_angle(s.start[0].beta)};
  const JointPose to{quantize_angle(200 * kRadPerDeg), quantize_angle(150 * kRadPerDeg)};
  ASSERT_GT(pose_clearance(s, 0, to, 1, s.start[1]), p.params.guard_clearance_mm);
  const LatticeSearch search(p, 0, s.start);
  const auto path = search.path(from, to, 100000);
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->front().alpha, from.alpha);
  EXPECT_EQ(path->back().alpha, to.alpha);
  EXPECT_EQ(path->back().beta, to.beta);
  // As a trajectory, the neighbour holding: the checker finds no collision, speed or range fault.
  Trajectory t;
  t.positioners = 2;
  for (size_t k = 0; k < path->size(); ++k) {
    t.times.push_back(static_cast<double>(k) * p.params.dt_s);
    t.alpha.insert(t.alpha.end(), {(*path)[k].alpha, s.start[1].alpha});
    t.beta.insert(t.beta.end(), {(*path)[k].beta, s.start[1].beta});
  }
  const CheckResult c = check_trajectory(s, t);
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
  EXPECT_GE(c.min_clearance_mm[0], p.params.guard_clearance_mm - 1e-4);
}

// A place aside is the nearest clear of the other's path that `accept` takes: refusing the
// nearest gives another, no nearer, and as clear.
TEST(Lattice, APlaceAsideIsTheNearestTheCallerAccepts) {
  Layout l;
  l.origin = "test layout";
  l.positioners = {
      testing::layout_entry(1, {0, 0}),
      testing::layout_entry(2, {kPitch, 0}, JointPose{std::numbers::pi, 0.5 * std::numbers::pi})};
  const Scene s = make_scene(load_model("moons"), l, TargetSet{}, "two units");
  const Problem p = make_problem(s, PlannerParams{});
  std::vector<JointPose> poses(2);
  for (size_t i = 0; i < 2; ++i)
    poses[i] = {quantize_angle(s.start[i].alpha), quantize_angle(s.start[i].beta)};
  // The other's path: its fiber swept through where this one's arm is.
  const StepPath path = {poses[0], {quantize_angle(0.1), poses[0].beta}};
  const LatticeSearch search(p, 1, poses);
  const auto nearest = search.park(poses[1], 0, path, 100000);
  ASSERT_TRUE(nearest.has_value());
  int asked = 0;
  const auto other = search.park(poses[1], 0, path, 100000, [&](const JointPose& q) {
    ++asked;
    return !(q == nearest->back());
  });
  ASSERT_TRUE(other.has_value());
  EXPECT_GE(asked, 2);
  EXPECT_FALSE(other->back() == nearest->back());
  EXPECT_GE(other->size(), nearest->size());
  for (const JointPose& q : path)
    EXPECT_GE(pose_clearance(s, 1, other->back(), 0, q), p.params.guard_clearance_mm);
  // Refusing every place: none.
  EXPECT_FALSE(search.park(poses[1], 0, path, 2000, [](const JointPose&) { return false; }));
}

// SDSS-V's per-unit stops are off the file's 1e-6° grid, and a folded unit stands on one: its
// lattice must hold that pose, or it can neither step aside nor be searched at all.
TEST(Lattice, AUnitStandingOnAStopOffTheGridIsOnItsLattice) {
  Scene s = two_units(JointPose{std::numbers::pi, 0.5 * std::numbers::pi});
  const double stop = 180.2723525 * kRadPerDeg;
  s.arms[0].beta.max = stop;
  s.start[0].beta = stop;
  const Problem p = make_problem(s, PlannerParams{});
  const JointPose on{quantize_angle(s.start[0].alpha), quantize_angle(stop)};
  const JointGrid grid(p, 0);
  ASSERT_TRUE(grid.window(JointGrid::units(on)).has_value());
  const JointPose off{on.alpha, quantize_angle(150 * kRadPerDeg)};
  const auto path = LatticeSearch(p, 0, s.start).path(on, off, 10000);
  ASSERT_TRUE(path.has_value());
  EXPECT_EQ(path->front(), on);
  EXPECT_EQ(path->back(), off);
}

TEST(Lattice, NoPathToAPoseInsideTheNeighbour) {
  const Scene s = two_units(JointPose{std::numbers::pi, 0.5 * std::numbers::pi});
  const Problem p = make_problem(s, PlannerParams{});
  // The mover's arm straight at the neighbour's base: it overlaps the neighbour's arm.
  const JointPose to{0, 0};
  ASSERT_LT(pose_clearance(s, 0, to, 1, s.start[1]), 0.0);
  const JointPose from{quantize_angle(s.start[0].alpha), quantize_angle(s.start[0].beta)};
  EXPECT_FALSE(LatticeSearch(p, 0, s.start).path(from, to, 100000).has_value());
}

// Two at once: the mover's way to its goal passes where the neighbour's arm stands, and the
// neighbour must end where it started. The two paths, sample by sample, keep the limits and the
// clearance, and end exactly at the goals.
TEST(PairSearch, TwoMovingTogetherEndAtTheirGoalsClearOfEachOther) {
  const Scene s = two_units(JointPose{std::numbers::pi, 0.5 * std::numbers::pi});
  const Problem p = make_problem(s, PlannerParams{});
  std::vector<JointPose> poses = s.start;
  for (JointPose& q : poses) q = {quantize_angle(q.alpha), quantize_angle(q.beta)};
  const JointPose to{quantize_angle(10 * kRadPerDeg), quantize_angle(40 * kRadPerDeg)};
  long spent = 0;
  const auto both = pair_path(p, 0, 1, poses, to, poses[1], 200000, &spent);
  ASSERT_TRUE(both.has_value());
  EXPECT_GT(spent, 0);
  const auto& [a, b] = *both;
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.front(), poses[0]);
  EXPECT_EQ(b.front(), poses[1]);
  EXPECT_EQ(a.back(), to);
  EXPECT_EQ(b.back(), poses[1]);
  Trajectory t;
  t.positioners = 2;
  for (size_t k = 0; k < a.size(); ++k) {
    t.times.push_back(static_cast<double>(k) * p.params.dt_s);
    t.alpha.insert(t.alpha.end(), {a[k].alpha, b[k].alpha});
    t.beta.insert(t.beta.end(), {a[k].beta, b[k].beta});
  }
  const CheckResult c = check_trajectory(s, t);
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
  EXPECT_GE(c.min_clearance_mm[0], p.params.guard_clearance_mm - 1e-4);
}

TEST(PairSearch, NoneWhereTheTwoGoalsClash) {
  const Scene s = two_units(JointPose{std::numbers::pi, 0.5 * std::numbers::pi});
  const Problem p = make_problem(s, PlannerParams{});
  std::vector<JointPose> poses = s.start;
  for (JointPose& q : poses) q = {quantize_angle(q.alpha), quantize_angle(q.beta)};
  // The mover's goal reaches into the neighbour's arm where the neighbour must end.
  const JointPose into{0.0, 0.0};
  ASSERT_LT(pose_clearance(s, 0, into, 1, poses[1]), p.params.guard_clearance_mm);
  long spent = 0;
  EXPECT_FALSE(pair_path(p, 0, 1, poses, into, poses[1], 20000, &spent).has_value());
  EXPECT_LE(spent, 20000);
}

// Played one after another, each part from where the ones before left everyone, the others
// holding.
Trajectory one_after_another(const std::vector<JointPose>& poses,
                             const std::vector<std::pair<size_t, StepPath>>& parts, double dt) {
  Trajectory t;
  t.positioners = poses.size();
  std::vector<JointPose> now = poses;
  const auto record = [&] {
    t.times.push_back(static_cast<double>(t.times.size()) * dt);
    for (const JointPose& q : now) t.alpha.push_back(q.alpha), t.beta.push_back(q.beta);
  };
  record();
  for (const auto& [who, path] : parts)
    for (size_t k = 1; k < path.size(); ++k) {
      now[who] = path[k];
      record();
    }
  return t;
}

// Two units, both enabled, the second's arm bent towards the first.
Scene two_enabled() {
  Layout l;
  l.origin = "test layout";
  l.positioners = {
      testing::layout_entry(1, {0, 0}),
      testing::layout_entry(2, {kPitch, 0}, JointPose{std::numbers::pi, 0.5 * std::numbers::pi})};
  return make_scene(load_model("moons"), l, TargetSet{}, "two units");
}

// The neighbour folds its arm where its alpha stands, the mover goes, and the neighbour unfolds to
// where it was: played in that order, the move keeps the limits and the clearance.
TEST(FoldAside, TheOneInTheWayFoldsAndComesBack) {
  const Scene s = two_enabled();
  const Problem p = make_problem(s, PlannerParams{});
  std::vector<JointPose> poses = s.start;
  for (JointPose& q : poses) q = {quantize_angle(q.alpha), quantize_angle(q.beta)};
  std::vector<JointPose> goal = poses;
  goal[0] = {quantize_angle(10 * kRadPerDeg), quantize_angle(40 * kRadPerDeg)};
  const auto parts = fold_aside(p, 0, {1}, poses, goal, {1, 0}, 60000);
  ASSERT_TRUE(parts.has_value());
  ASSERT_EQ(parts->size(), 3u);
  EXPECT_EQ((*parts)[0].first, 1u);
  EXPECT_EQ((*parts)[0].second.back(), (JointPose{poses[1].alpha, folded_beta(s.arms[1])}))
      << "folded where its alpha stands";
  EXPECT_NE(poses[1].beta, folded_beta(s.arms[1]));
  EXPECT_EQ((*parts)[1].first, 0u);
  EXPECT_EQ((*parts)[2].first, 1u);
  const Trajectory t = one_after_another(poses, *parts, p.params.dt_s);
  EXPECT_EQ(t.pose(t.samples() - 1, 0), goal[0]);
  EXPECT_EQ(t.pose(t.samples() - 1, 1), poses[1]);
  const CheckResult c = check_trajectory(s, t);
  EXPECT_TRUE(c.ok()) << c.collisions.size() << " collisions, " << c.violations.size()
                      << " violations";
  EXPECT_GE(c.min_clearance_mm[0], p.params.guard_clearance_mm - 1e-4);
}

// Where the mover's goal is in the neighbour's way back, a neighbour with a target of its own
// cannot fold aside for it; one without a target stays folded.
TEST(FoldAside, OnlyOneWithoutATargetMayStayFolded) {
  const Scene s = two_enabled();
  Problem p = make_problem(s, PlannerParams{});
  std::vector<JointPose> poses = s.start;
  for (JointPose& q : poses) q = {quantize_angle(q.alpha), quantize_angle(q.beta)};
  std::vector<JointPose> goal = poses;
  // Where the neighbour's arm stands, clear of it folded.
  goal[0] = {quantize_angle(-80 * kRadPerDeg), quantize_angle(50 * kRadPerDeg)};
  ASSERT_LT(pose_clearance(s, 0, goal[0], 1, poses[1]), p.params.guard_clearance_mm);
  ASSERT_GT(pose_clearance(s, 0, goal[0], 1, {poses[1].alpha, folded_beta(s.arms[1])}), 10.0);
  p.kind[1] = GoalKind::kHold;
  const auto stays = fold_aside(p, 0, {1}, poses, goal, {1, 0}, 60000);
  ASSERT_TRUE(stays.has_value());
  ASSERT_EQ(stays->size(), 2u);
  EXPECT_EQ(stays->back().first, 0u);
  EXPECT_EQ(stays->back().second.back(), goal[0]);
  EXPECT_TRUE(check_trajectory(s, one_after_another(poses, *stays, p.params.dt_s)).ok());
  p.kind[1] = GoalKind::kTarget;
  EXPECT_FALSE(fold_aside(p, 0, {1}, poses, goal, {1, 0}, 60000).has_value());
}

// A goal a hair off the searches' grid: each search stops at the pose it stands on, next to the
// goal, and the stage once accepted that (a move that brings nobody home) every round, for ever.
// A random field of SDSS-V's geometry as kaiju plans it (1027 robots, parities given): the robots
// within three pitches of `centre`, every one on its target but those of `short_of` (id, pose in
// degrees), as a plan of that field left them, and the finishing stage run on them.
struct Cluster {
  Scene scene;
  Problem problem;
  Trajectory tr;
  std::vector<size_t> short_of;  // their indices
};

Cluster sdssv_cluster(uint64_t seed, int centre,
                      const std::vector<std::pair<int, JointPose>>& short_of) {
  const Model model =
      load_model(std::string(FIBERTWIN_SOURCE_DIR) + "/models/examples/sdssv-kaiju.json");
  const Layout full = hex_layout(1027, model.pitch_mm);
  FieldOptions field;
  field.seed = seed;
  const TargetSet all = random_field(model, full, field);
  const auto base_of = [&](int id) {
    for (const LayoutEntry& e : full.positioners)
      if (e.id == id) return e.base;
    return Vec2(1e9, 1e9);
  };
  const auto near_centre = [&](int id) {
    return (base_of(id) - base_of(centre)).norm() < 3 * model.pitch_mm;
  };
  Layout near;
  near.origin = "sdssv 1027 around one robot";
  TargetSet targets;
  targets.origin = "sdssv 1027";
  for (const LayoutEntry& e : full.positioners)
    if (near_centre(e.id)) near.positioners.push_back(e);
  for (const Target& t : all.targets)
    if (near_centre(t.id)) targets.targets.push_back(t);
  Cluster c{make_scene(model, near, targets, "sdssv cluster"), {}, {}, {}};
  c.problem = make_problem(c.scene, PlannerParams{});
  const size_t n = c.problem.size();
  std::vector<JointPose> at = c.problem.goal;
  for (const auto& [id, deg] : short_of)
    for (size_t i = 0; i < n; ++i)
      if (c.scene.layout.positioners[i].id == id) {
        EXPECT_EQ(c.problem.kind[i], GoalKind::kTarget) << id;
        at[i] = {quantize_angle(deg.alpha * kRadPerDeg), quantize_angle(deg.beta * kRadPerDeg)};
        c.short_of.push_back(i);
      }
  EXPECT_EQ(c.short_of.size(), short_of.size());
  c.tr.positioners = n;
  for (int k = 0; k < 2; ++k) {
    c.tr.times.push_back(0.05 * k);
    for (const JointPose& q : at) c.tr.alpha.push_back(q.alpha), c.tr.beta.push_back(q.beta);
  }
  return c;
}

TEST(Finish, ANeighbourWithNowhereToStepIsGoneRound) {
  // Seed 5: the move left robot 838 folded and its neighbour 850 at its start. 838's one path
  // through its neighbours crossed 850 as well as 937, and 850, folded, had no place aside clear
  // of it; the path round 850 needs only 937 to step aside (and 850's target is free once 838
  // has gone).
  Cluster c = sdssv_cluster(5, 838, {{838, {2.399998, 182.999997}}, {850, {0, 180}}});
  const Finish f = finish(c.problem, c.problem.goal, c.tr, 2000);
  EXPECT_EQ(f.brought, 2);
  EXPECT_GE(f.stepped, 1);
  for (size_t i : c.short_of) EXPECT_EQ(c.tr.pose(c.tr.samples() - 1, i), c.problem.goal[i]);
  const CheckResult check = check_trajectory(c.scene, c.tr);
  EXPECT_TRUE(check.collisions.empty()) << check.collisions.size() << " collisions";
}

TEST(Finish, TheOthersStepAsideWhileTheOneThatCannotComeBackMovesWithIt) {
  // Seed 3: robot 246 at its start, its path through 204 and 228, and 228 can step aside but
  // not come back once 246 has arrived: 204 steps aside, 228 and 246 move together, 204 returns.
  Cluster c = sdssv_cluster(3, 246, {{246, {0, 180}}});
  const Finish f = finish(c.problem, c.problem.goal, c.tr, 2000);
  EXPECT_EQ(f.brought, 1);
  EXPECT_EQ(f.stepped, 2);
  std::vector<int> moved;
  for (size_t i = 0; i < c.problem.size(); ++i)
    for (size_t k = 1; k < c.tr.samples(); ++k)
      if (c.tr.pose(k, i) != c.tr.pose(0, i)) {
        moved.push_back(c.scene.layout.positioners[i].id);
        break;
      }
  EXPECT_EQ(moved, (std::vector<int>{204, 228, 246}));
  EXPECT_EQ(c.tr.pose(c.tr.samples() - 1, c.short_of[0]), c.problem.goal[c.short_of[0]]);
  for (size_t i = 0; i < c.problem.size(); ++i)
    EXPECT_EQ(c.tr.pose(c.tr.samples() - 1, i), c.problem.goal[i]) << "robot " << i;
  const CheckResult check = check_trajectory(c.scene, c.tr);
  EXPECT_TRUE(check.collisions.empty()) << check.collisions.size() << " collisions";
}

TEST(Finish, ANeighbourBesideBothFoldsSoThatTwoCanPass) {
  // Seed 1: robot 795 short of its target, its way through 807, and the two cannot pass moving
  // together as the others stand; once 706 (beside both) has folded they can, and 706 unfolds.
  Cluster c = sdssv_cluster(1, 795, {{795, {2.400001, 182.999997}}});
  const Finish f = finish(c.problem, c.problem.goal, c.tr, 2000);
  EXPECT_EQ(f.brought, 1);
  EXPECT_GE(f.folded, 1);
  for (size_t i = 0; i < c.problem.size(); ++i)
    EXPECT_EQ(c.tr.pose(c.tr.samples() - 1, i), c.problem.goal[i])
        << "robot " << c.scene.layout.positioners[i].id;
  const CheckResult check = check_trajectory(c.scene, c.tr);
  EXPECT_TRUE(check.collisions.empty()) << check.collisions.size() << " collisions";
}

TEST(Finish, AGoalOffTheGridThatNoSearchReachesEndsTheStage) {
  const Scene s = two_units(JointPose{std::numbers::pi, 0.5 * std::numbers::pi});
  Problem p = make_problem(s, PlannerParams{});
  p.kind[0] = GoalKind::kTarget;
  const JointPose here{quantize_angle(s.start[0].alpha), quantize_angle(s.start[0].beta)};
  std::vector<JointPose> goal{here, s.start[1]};
  goal[0].beta += 1e-7;  // about 6e-6 degrees: off the 1e-6 degree grid of every pose
  Trajectory tr;
  tr.positioners = 2;
  for (int k = 0; k < 3; ++k) {
    tr.times.push_back(0.05 * k);
    tr.alpha.insert(tr.alpha.end(), {here.alpha, s.start[1].alpha});
    tr.beta.insert(tr.beta.end(), {here.beta, s.start[1].beta});
  }
  const Finish f = finish(p, goal, tr, 200);
  EXPECT_EQ(f.brought, 0);
  EXPECT_LE(tr.samples(), 201u);
}

TEST(Finish, BringsHomeWhatTheForwardDescentLeavesShort) {
  // The fields of Diagnose.EachKindOnASmallField...: one deadlock of every kind going forward.
  for (auto [n, seed] : {std::pair{7, 8}, {7, 45}, {7, 5}, {7, 44}, {7, 63}, {19, 77}}) {
    const std::string name = "hex " + std::to_string(n) + " seed " + std::to_string(seed);
    const Scene s = testing::hex_scene(n, static_cast<uint64_t>(seed));
    const Problem p = make_problem(s, PlannerParams{});
    const PlanResult descent = forward_plan(s, false);
    ASSERT_LT(converged(descent), sent(p)) << name;
    const PlanResult r = forward_plan(s, true);
    EXPECT_EQ(converged(r), sent(p)) << name;
    EXPECT_GE(r.finished, 1) << name;
    EXPECT_TRUE(r.deadlocks.empty()) << name;
    const CheckResult c = check_trajectory(s, r.trajectory);
    EXPECT_TRUE(c.ok()) << name << ": " << c.collisions.size() << " collisions";
    EXPECT_EQ(c.converged, converged(r)) << name;
  }
}

TEST(Finish, OnAHundredSmallFieldsEveryTargetIsReached) {
  // Measured (docs/performance.md): the descents alone leave 4 of 1900 short on these fields.
  int short_of = 0;
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    const Scene s = testing::hex_scene(19, seed);
    const PlanResult r = plan(make_problem(s, PlannerParams{}));
    short_of += static_cast<int>(r.deadlocks.size());
    EXPECT_TRUE(check_trajectory(s, r.trajectory).ok()) << "seed " << seed;
  }
  EXPECT_EQ(short_of, 0);
}

TEST(Finish, SameTrajectoryForAnyThreadCount) {
  const Scene s = testing::hex_scene(61, 4);
  const PlanResult one = forward_plan(s, true, 1), two = forward_plan(s, true, 2);
  EXPECT_GE(one.finished, 1);
  EXPECT_EQ(one.trajectory.times, two.trajectory.times);
  EXPECT_EQ(one.trajectory.alpha, two.trajectory.alpha);
  EXPECT_EQ(one.trajectory.beta, two.trajectory.beta);
}

TEST(Finish, TheAsynchronousGuardHoldsForTheFinishingMoves) {
  const Scene s = testing::hex_scene(61, 4);
  const PlanResult r = forward_plan(s, true, 1, true);
  EXPECT_GE(r.finished, 1);
  const CheckResult c = check_trajectory(s, r.trajectory, 1, true);
  EXPECT_TRUE(c.ok()) << c.timing_collisions.size() << " steps not apart, " << c.collisions.size()
                      << " collisions";
}

TEST(Finish, AGivenMaximumTimeCapsTheWholeMove) {
  const Scene s = testing::hex_scene(61, 4);
  PlannerParams params;
  params.reverse = false;
  const Problem p = make_problem(s, params);
  params.max_time_s = std::max(2 * p.lower_bound_s, p.lower_bound_s + 10);
  const PlanResult capped = plan(make_problem(s, params));
  EXPECT_LE(capped.makespan_s, params.max_time_s + 1e-9);
  const PlanResult open = plan(p);
  EXPECT_LE(open.makespan_s, params.finish_time_factor * p.lower_bound_s + 1e-9);
  EXPECT_GE(converged(open), converged(capped));
}

TEST(Finish, EveryMoonsSoftwareTestCaseComplete) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  const std::string dir = testing::shared_data(
      "moons/from_Stefano/VLT-TRE-MON-14620-3010 Fibre Positioner Software Test Cases/");
  const Model model = load_model("moons");
  int cases = 0;
  for (int n : {2, 3, 4, 5, 6, 19})
    for (int k = 0; k <= 15; ++k) {
      const std::string targets =
          dir + "targets_" + std::to_string(n) + "fp_case_" + std::to_string(k) + ".txt";
      if (!std::filesystem::exists(targets)) continue;
      const Layout layout =
          read_any_layout(dir + "config_" + std::to_string(n) + "fp_cases.cfg", model);
      const Scene s = make_scene(model, layout, read_any_targets(targets, layout), targets, true);
      const PlanResult r = plan(make_problem(s, PlannerParams{}));
      ++cases;
      EXPECT_TRUE(check_trajectory(s, r.trajectory).ok()) << targets;
      EXPECT_TRUE(r.deadlocks.empty()) << targets << ": " << r.deadlocks.size() << " short";
    }
  EXPECT_EQ(cases, 30);
}

}  // namespace
}  // namespace fibertwin
