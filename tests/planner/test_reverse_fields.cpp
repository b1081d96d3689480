// The reverse strategy and the diagnosis on full fields and the MOONS software test cases: seconds
// in the release build, minutes under the sanitizers (label heavy, like test_fields.cpp).
#include <filesystem>
#include <set>

#include <gtest/gtest.h>

#include "planner/check.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "scenes/scene.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

enum class Strategy { kForward, kReverse };

int converged(const PlanResult& r) {
  int c = 0;
  for (Outcome o : r.outcome) c += o == Outcome::kConverged;
  return c;
}

PlanResult plan_with(const Scene& s, Strategy strategy) {
  PlannerParams params;
  params.reverse = strategy == Strategy::kReverse;
  params.finish = false;  // the descents alone: the finishing searches are tested in test_finish
  params.compact = false;
  return plan(make_problem(s, params));
}

TEST(Reverse, ReachesMoreTargetsThanForwardAndStaysCollisionFree) {
  int forward = 0, reverse = 0;
  for (uint64_t seed : {1, 2, 3}) {
    const Scene s = testing::hex_scene(169, seed);
    const PlanResult f = plan_with(s, Strategy::kForward);
    const PlanResult r = plan_with(s, Strategy::kReverse);
    forward += converged(f);
    reverse += converged(r);
    const CheckResult c = check_trajectory(s, r.trajectory);
    EXPECT_TRUE(c.ok()) << "seed " << seed << ": " << c.collisions.size() << " collisions, "
                        << c.violations.size() << " violations";
    const Problem p = make_problem(s, PlannerParams{});
    EXPECT_LE(r.makespan_s, std::max(2 * p.lower_bound_s, p.lower_bound_s + 10) + 1e-9);
    EXPECT_GE(r.reverse_rounds, 1);
  }
  EXPECT_GT(reverse, forward);
}

TEST(Reverse, MoonsSoftwareTestCasesReachMoreThanForward) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  // The deadlock cases of VLT-TRE-MON-14620-3010, 2 and 19 positioners.
  const std::string dir = testing::shared_data(
      "moons/from_Stefano/VLT-TRE-MON-14620-3010 Fibre Positioner Software Test Cases/");
  int forward_complete = 0, reverse_complete = 0, cases = 0;
  for (int n : {2, 19})
    for (int k = 1; k <= (n == 2 ? 15 : 10); ++k) {
      const std::string targets =
          dir + "targets_" + std::to_string(n) + "fp_case_" + std::to_string(k) + ".txt";
      if (!std::filesystem::exists(targets)) continue;
      const Model model = load_model("moons");
      const Layout layout =
          read_any_layout(dir + "config_" + std::to_string(n) + "fp_cases.cfg", model);
      const Scene s = make_scene(model, layout, read_any_targets(targets, layout), targets);
      const Problem p = make_problem(s, PlannerParams{});
      int feasible = 0;
      for (GoalKind kind : p.kind) feasible += kind == GoalKind::kTarget;
      const PlanResult f = plan_with(s, Strategy::kForward), r = plan_with(s, Strategy::kReverse);
      forward_complete += converged(f) == feasible;
      reverse_complete += converged(r) == feasible;
      EXPECT_TRUE(check_trajectory(s, r.trajectory).ok()) << targets;
      ++cases;
    }
  ASSERT_GT(cases, 0);
  EXPECT_GT(reverse_complete, forward_complete);
}

// The last positioner of this field left short (of the hundred fields of docs/performance.md)
// needed a neighbour to step aside to a place from which it can come back once the first has
// arrived: the nearest place aside was walled in by the arrival, and the field ended one short.
TEST(Finish, OnAFullFieldTheNeighbourStepsAsideWhereItCanComeBack) {
  const Scene s = testing::hex_scene(1051, 11);
  const PlanResult r = plan(make_problem(s, PlannerParams{}));
  EXPECT_TRUE(r.deadlocks.empty()) << r.deadlocks.size() << " left short";
  EXPECT_GE(r.finished, 1);
  EXPECT_TRUE(check_trajectory(s, r.trajectory).ok());
}

// On SDSS-V's geometry a robot of this field finds no way home past its neighbours but through
// their folds: they fold their beta arms where their alphas stand, it goes home among them, and
// they unfold. (Seed 8 was such a field until the searches also went round a neighbour with
// nowhere to step and let the others step aside for two moving together: then none of seeds
// 1-16 but 7 folds.)
TEST(Finish, OnSdssvGeometryTheNeighboursInTheWayFoldAndUnfold) {
  const Model model =
      load_model(std::string(FIBERTWIN_SOURCE_DIR) + "/models/examples/sdssv-kaiju.json");
  const Layout layout = hex_layout(271, model.pitch_mm);
  FieldOptions field;
  field.seed = 7;
  const Scene s = make_scene(model, layout, random_field(model, layout, field), "sdssv");
  const PlanResult r = plan(make_problem(s, PlannerParams{}));
  EXPECT_EQ(converged(r), 270);
  EXPECT_TRUE(r.deadlocks.empty()) << r.deadlocks.size() << " left short";
  EXPECT_GE(r.folded_aside, 1);
  EXPECT_LE(r.folded_aside, r.stepped_aside);
  EXPECT_TRUE(check_trajectory(s, r.trajectory).ok());
}

TEST(Diagnose, EveryPositionerLeftShortOnAFullFieldHasAKindAndNeighboursAsBlockers) {
  const Scene s = testing::hex_scene(397, 2);
  const Problem p = make_problem(s, PlannerParams{});
  const PlanResult r = plan(p);
  size_t short_of = 0;
  for (size_t i = 0; i < p.size(); ++i)
    short_of += p.kind[i] == GoalKind::kTarget && r.outcome[i] != Outcome::kConverged;
  ASSERT_EQ(r.deadlocks.size(), short_of);
  const std::set<std::string> kinds{"out of time",  "target occupied",
                                    "head-on pair", "cycle",
                                    "chain",        "converged neighbour in the way",
                                    "obstacle",     "zones"};
  for (const Deadlock& d : r.deadlocks) {
    EXPECT_TRUE(kinds.count(d.kind)) << d.kind;
    EXPECT_GE(d.since_s, 0);
    EXPECT_LE(d.since_s, r.makespan_s);
    std::set<int> neighbours;
    for (int k : p.pairs_of[d.index]) {
      const auto [a, b] = p.pairs[k];
      neighbours.insert(s.layout.positioners[static_cast<size_t>(a) == d.index ? b : a].id);
    }
    for (int id : d.blockers) EXPECT_TRUE(neighbours.count(id)) << id;
  }
}

}  // namespace
}  // namespace fibertwin
