// DESI's move tables made from plans (issue 12): every rule of the firmware kept, the replay as
// the firmware runs it collision free and ending where the plan ends, rows refined where the
// first tables touched, and the same tables for any thread count.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "models/drive.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/move_table_export.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

struct Planned {
  Scene scene;
  PlanResult plan;
};

Planned desi_field(int n, uint64_t seed) {
  const Model model = load_model("desi");
  const Layout layout = hex_layout(n, model.pitch_mm);
  FieldOptions field;
  field.seed = seed;
  Planned p{make_scene(model, layout, random_field(model, layout, field), "desi hex"), {}};
  p.plan = plan(make_problem(p.scene, PlannerParams{}));
  return p;
}

// What a table exported from `p` must be: within every rule, clear in check (swept, on the real
// envelope), every target the plan reached reached, every unit at the plan's final pose to within
// a creep step.
void expect_sound(const Planned& p, const MoveTableExport& e) {
  const DriveRules& rules = *p.scene.model.drive;
  EXPECT_TRUE(move_table_violations(p.scene, e.table).empty());
  const Trajectory replay = move_table_trajectory(e.table, p.scene, "test");
  const CheckResult c = check_trajectory(p.scene, replay, 1);
  EXPECT_TRUE(c.collisions.empty()) << c.collisions.size();
  EXPECT_TRUE(c.violations.empty()) << c.violations.size();
  const CheckResult planned = check_trajectory(p.scene, p.plan.trajectory, 1);
  EXPECT_EQ(c.converged, planned.converged);
  EXPECT_GE(c.min_clearance_mm[0], e.min_clearance_mm - 2 * e.margin_mm - 1e-4);
  const size_t last = replay.samples() - 1, plan_last = p.plan.trajectory.samples() - 1;
  for (size_t i = 0; i < p.scene.layout.positioners.size(); ++i) {
    EXPECT_NEAR(replay.pose(last, i).alpha, p.plan.trajectory.pose(plan_last, i).alpha,
                rules.creep_step);
    EXPECT_NEAR(replay.pose(last, i).beta, p.plan.trajectory.pose(plan_last, i).beta,
                rules.creep_step);
  }
  EXPECT_LE(e.max_rows, static_cast<size_t>(rules.max_rows));
  EXPECT_GE(e.makespan_s, p.plan.makespan_s);
}

// On this field the first tables touch: the rows of the units involved are refined until the
// replay is clear.
TEST(MoveTableExport, RowsAreRefinedWhereTheFirstTablesTouch) {
  const Planned p = desi_field(169, 5);
  const MoveTableExport e = export_move_table(p.scene, p.plan.trajectory, 1, "plan.csv");
  EXPECT_GT(e.rounds, 1);
  EXPECT_GT(e.refined, 0);
  expect_sound(p, e);
  // Every moving unit's table ends with DESI's antibacklash approach, made the quicker of two
  // ways: the last row turns each joint to 3 degrees past its goal against the final approach
  // (theta above, phi below) and the final creep comes back (to within the half cruise step the
  // row could not make: 17 creep steps); or, as DESI's software writes it, a backup row of 3
  // degrees after the last and the final creep back. Most take the first, a creep row fewer.
  const DriveRules& r = *p.scene.model.drive;
  const int creep3 = axis_for(r, 3 * kRadPerDeg, false).steps;
  size_t folded = 0, desi_way = 0;
  for (const MoveTable::Unit& u : e.table.units)
    if (u.rows.size() >= 2) {
      const MoveTable::Row &c = u.rows.back(), &before = u.rows[u.rows.size() - 2];
      folded += !c.axis[0].cruise && !c.axis[1].cruise &&
                std::abs(c.axis[0].steps + creep3) <= 17 &&
                std::abs(c.axis[1].steps - creep3) <= 17;
      desi_way += !before.axis[0].cruise && before.axis[0].steps == creep3 &&
                  !before.axis[1].cruise && before.axis[1].steps == -creep3;
    }
  EXPECT_GT(folded, e.table.units.size() / 2);
  EXPECT_GT(desi_way, 0u);
  EXPECT_LT(desi_way, folded / 4);
  const MoveTableExport two = export_move_table(p.scene, p.plan.trajectory, 2, "plan.csv");
  ASSERT_EQ(two.table.units.size(), e.table.units.size());
  for (size_t k = 0; k < e.table.units.size(); ++k) {
    const MoveTable::Unit &a = e.table.units[k], &b = two.table.units[k];
    ASSERT_EQ(a.rows.size(), b.rows.size());
    for (size_t j = 0; j < a.rows.size(); ++j) {
      EXPECT_EQ(a.rows[j].pause_ms, b.rows[j].pause_ms);
      EXPECT_EQ(a.rows[j].axis[0].steps, b.rows[j].axis[0].steps);
      EXPECT_EQ(a.rows[j].axis[1].steps, b.rows[j].axis[1].steps);
    }
  }
}

// Where a unit's antibacklash backup would touch a neighbour at the end of the move, its table
// goes without it: the final creep alone brings it to its goal.
TEST(MoveTableExport, ABackupThatWouldTouchIsLeftOut) {
  const Planned p = desi_field(91, 2);
  const MoveTableExport e = export_move_table(p.scene, p.plan.trajectory, 1, "plan.csv");
  ASSERT_FALSE(e.backlash_skipped.empty());
  expect_sound(p, e);
  // Their final creep is what the last row's cruise steps left (half a step: 17 creep steps),
  // not a 3 degree approach.
  for (const MoveTable::Unit& u : e.table.units) {
    if (std::find(e.backlash_skipped.begin(), e.backlash_skipped.end(), u.id) ==
            e.backlash_skipped.end() ||
        u.rows.empty())
      continue;
    const MoveTable::Row& c = u.rows.back();
    for (int joint = 0; joint < 2; ++joint)
      if (!c.axis[joint].cruise) {
        EXPECT_LE(std::abs(c.axis[joint].steps), 17) << u.id;
      }
  }
}

TEST(MoveTableExport, APlanThatFailsCheckIsRefused) {
  Planned p = desi_field(19, 1);
  Trajectory& tr = p.plan.trajectory;
  ASSERT_GT(tr.samples(), 3u);
  tr.alpha[1 * tr.positioners + 3] += 1.0;  // a radian in one 0.05 s sample
  FIBERTWIN_EXPECT_THROWS_MESSAGE(export_move_table(p.scene, tr, 1, "plan.csv"), InputError,
                                  "plan.csv: the plan fails check");
}

}  // namespace
}  // namespace fibertwin
