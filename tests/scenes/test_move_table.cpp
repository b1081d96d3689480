// DESI's move tables (issue 12): rows timed as DESI's posmodel times them, replayed as the
// firmware runs them, every rule caught at its positioner and row, the file read back as written
// and bad files named.
#include <cmath>

#include <gtest/gtest.h>

#include "models/drive.h"
#include "models/error.h"
#include "scenes/generate.h"
#include "scenes/move_table.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

const DriveRules& desi_rules() {
  static const Model m = load_model("desi");
  return *m.drive;
}

// posmodel.motor_true_move's numbers for DESI's theta, worked by hand: 10 deg at the joint is
// 3373.59 motor degrees; less two ramps of 673.2, 614 cruise steps of 3.3; the move takes
// (614 x 3.3 + 4 x 673.2) / 59400 s. A 3 deg turn is too short to cruise: 10121 creep steps of
// 0.1 motor degrees at 900 motor degrees a second.
TEST(MoveTable, RowsAreTimedAsDesisSoftwareTimesThem) {
  const DriveRules& r = desi_rules();
  EXPECT_EQ(r.kind, DriveRules::Kind::kMoveTable);
  const MoveTable::Axis ten = axis_for(r, 10 * kRadPerDeg, true);
  EXPECT_TRUE(ten.cruise);
  EXPECT_EQ(ten.steps, 614);
  const AxisMotion m = axis_motion(r, ten);
  EXPECT_NEAR(m.time_s, (614 * 3.3 + 4 * 673.2) / 59400, 1e-12);
  EXPECT_NEAR(m.distance / kRadPerDeg, (614 * 3.3 + 2 * 673.2) / r.gear_ratio, 1e-9);
  const MoveTable::Axis three = axis_for(r, -3 * kRadPerDeg, true);
  EXPECT_FALSE(three.cruise);
  EXPECT_EQ(three.steps, -10121);
  EXPECT_NEAR(axis_motion(r, three).time_s, 1012.1 / 900, 1e-9);
  // Cruise only past two ramps and 180 motor degrees: 4.5246 deg at the joint.
  EXPECT_FALSE(axis_for(r, 4.52 * kRadPerDeg, true).cruise);
  EXPECT_TRUE(axis_for(r, 4.53 * kRadPerDeg, true).cruise);
  EXPECT_FALSE(axis_for(r, 30 * kRadPerDeg, false).cruise);
}

// The firmware's motion: from rest to cruise and back to rest over the ramps, continuous, never
// backwards, and at the row's end exactly its turn; creep at constant speed.
TEST(MoveTable, AnAxisRampsUpCruisesAndRampsDown) {
  const DriveRules& r = desi_rules();
  const MoveTable::Axis a = axis_for(r, 40 * kRadPerDeg, true);
  const AxisMotion m = axis_motion(r, a);
  const double ramp_s = 2 * r.ramp / r.cruise_speed;
  EXPECT_NEAR(axis_turned(r, a, ramp_s), r.ramp, 1e-12);
  EXPECT_NEAR(axis_turned(r, a, m.time_s - ramp_s), m.distance - r.ramp, 1e-12);
  EXPECT_EQ(axis_turned(r, a, m.time_s), m.distance);
  EXPECT_EQ(axis_turned(r, a, m.time_s + 1), m.distance);
  EXPECT_EQ(axis_turned(r, a, 0), 0);
  double before = 0;
  const double dt = 1e-5;
  for (double t = dt; t < m.time_s; t += dt) {
    const double q = axis_turned(r, a, t);
    EXPECT_GE(q, before);
    EXPECT_LE(q - before, r.cruise_speed * dt * (1 + 1e-9));  // never faster than cruise
    before = q;
  }
  const MoveTable::Axis c = axis_for(r, -2 * kRadPerDeg, true);
  EXPECT_NEAR(axis_turned(r, c, 0.5), -0.5 * r.creep_speed, 1e-12);
}

Scene desi_scene(int n) {
  const Model model = load_model("desi");
  const Layout layout = hex_layout(n, model.pitch_mm);
  return make_scene(model, layout, random_field(model, layout, FieldOptions{}), "desi hex");
}

MoveTable one_row_each(const Scene& s) {
  MoveTable t{s.model.drive->name, s.model.name, {}};
  for (size_t i = 0; i < s.layout.positioners.size(); ++i)
    t.units.push_back({s.layout.positioners[i].id, s.start[i], {}, {}});
  return t;
}

TEST(MoveTable, EveryRuleIsCaughtAtItsRow) {
  const Scene s = desi_scene(7);
  const DriveRules& r = *s.model.drive;
  const auto broken = [&](const MoveTable& t) {
    std::vector<std::string> out;
    for (const WaveformViolation& v : move_table_violations(s, t))
      out.push_back(v.message().substr(0, v.message().find(" (t ")) + ": " + v.rule);
    return out;
  };
  MoveTable t = one_row_each(s);
  EXPECT_TRUE(broken(t).empty());
  const int id = t.units[2].id;
  const std::string who = "positioner " + std::to_string(id);
  // A cruise of 50 steps (165 motor degrees) is shorter than posmodel ever cruises.
  t.units[2].rows.push_back({{{50, true}, {0, false}}, 0});
  EXPECT_EQ(broken(t),
            std::vector<std::string>{who + " alpha row 0: cruise too short (motor degrees)"});
  // Beta (at 180, its range to 185) turned 10 deg on: past its stop.
  t = one_row_each(s);
  t.units[2].rows.push_back({{{0, false}, axis_for(r, 10 * kRadPerDeg, true)}, 0});
  EXPECT_EQ(broken(t), std::vector<std::string>{who + " beta row 0: range"});
  t = one_row_each(s);
  t.units[2].rows.assign(51, MoveTable::Row{{{0, false}, {0, false}}, 10});
  t.units[2].rows[3].pause_ms = r.max_pause_ms + 1;
  EXPECT_EQ(broken(t), (std::vector<std::string>{who + " alpha row 50: max rows",
                                                 who + " alpha row 3: pause"}));
  t = one_row_each(s);
  t.units[2].rows.push_back({{{-1000, true}, {0, false}}, 0});
  t.units[2].move_time = {0.25};
  EXPECT_EQ(broken(t),
            std::vector<std::string>{
                who + " alpha row 0: move time (the rule set's firmware gives another)"});
  t = one_row_each(s);
  t.units.pop_back();
  EXPECT_EQ(broken(t).size(), 1u);
  t = one_row_each(s);
  t.rules = "moons-waveform";
  EXPECT_EQ(broken(t).size(), 1u);
}

// The replay: each row's joints start together, a unit's next row after the pause, every sample
// where the firmware has the joint, the end at the turns' sum.
TEST(MoveTable, TheReplayIsTheFirmwaresMotion) {
  const Scene s = desi_scene(7);
  const DriveRules& r = *s.model.drive;
  MoveTable t = one_row_each(s);
  const MoveTable::Row first{
      {axis_for(r, 20 * kRadPerDeg, true), axis_for(r, -30 * kRadPerDeg, true)}, 100};
  const MoveTable::Row second{{axis_for(r, -2 * kRadPerDeg, true), {0, false}}, 0};
  t.units[0].rows = {first, second};
  const Trajectory tr = move_table_trajectory(t, s, "test");
  const double first_end = row_move_time(r, first) + 0.1;
  const double end = first_end + row_move_time(r, second);
  EXPECT_NEAR(tr.times.back(), std::ceil(end / kMoveTableSampleS) * kMoveTableSampleS, 1e-9);
  for (size_t k = 0; k < tr.samples(); ++k) {
    const double t_s = tr.times[k];
    JointPose want = s.start[0];
    if (t_s < first_end) {
      want.alpha += axis_turned(r, first.axis[0], t_s);
      want.beta += axis_turned(r, first.axis[1], t_s);
    } else {
      want.alpha +=
          axis_motion(r, first.axis[0]).distance + axis_turned(r, second.axis[0], t_s - first_end);
      want.beta += axis_motion(r, first.axis[1]).distance;
    }
    ASSERT_NEAR(tr.pose(k, 0).alpha, want.alpha, 1e-12) << t_s;
    ASSERT_NEAR(tr.pose(k, 0).beta, want.beta, 1e-12) << t_s;
    ASSERT_EQ(tr.pose(k, 1).alpha, s.start[1].alpha);  // no rows: holds
  }
  // A pause of eleven days is no move to replay (and past the rule set's longest pause).
  t.units[0].rows[1].pause_ms = 1000000000;
  FIBERTWIN_EXPECT_THROWS_MESSAGE(move_table_trajectory(t, s, "t.json"), InputError,
                                  "more than the 600 s a replay takes");
  t.units[0].rows[1].pause_ms = 0;
  t.units.pop_back();
  FIBERTWIN_EXPECT_THROWS_MESSAGE(move_table_trajectory(t, s, "t.json"), InputError,
                                  "t.json: positioner 7 of");
}

TEST(MoveTable, WrittenAndReadBack) {
  const Scene s = desi_scene(7);
  const DriveRules& r = *s.model.drive;
  MoveTable t = one_row_each(s);
  t.units[4].rows = {{{{0, false}, {0, false}}, 250},
                     {{axis_for(r, 12 * kRadPerDeg, true), axis_for(r, -1 * kRadPerDeg, true)}, 7},
                     {{axis_for(r, 3 * kRadPerDeg, false), {0, false}}, 0}};
  const std::string path = testing::temp_dir() + "/t.json";
  write_move_table(path, t, r);
  const MoveTable back = read_move_table(path);
  EXPECT_EQ(back.rules, t.rules);
  EXPECT_EQ(back.model, t.model);
  ASSERT_EQ(back.units.size(), t.units.size());
  for (size_t k = 0; k < t.units.size(); ++k) {
    EXPECT_EQ(back.units[k].id, t.units[k].id);
    EXPECT_NEAR(back.units[k].start.alpha, t.units[k].start.alpha, 1e-8);
    ASSERT_EQ(back.units[k].rows.size(), t.units[k].rows.size());
    for (size_t j = 0; j < t.units[k].rows.size(); ++j) {
      EXPECT_EQ(back.units[k].rows[j].pause_ms, t.units[k].rows[j].pause_ms);
      for (int joint = 0; joint < 2; ++joint) {
        EXPECT_EQ(back.units[k].rows[j].axis[joint].steps, t.units[k].rows[j].axis[joint].steps);
        EXPECT_EQ(back.units[k].rows[j].axis[joint].cruise, t.units[k].rows[j].axis[joint].cruise);
      }
    }
  }
  EXPECT_TRUE(move_table_violations(s, back).empty());
}

TEST(MoveTable, ABadFileIsNamedWithItsLineAndField) {
  const std::string dir = testing::temp_dir();
  const std::string head =
      "{\"format\": \"fibertwin-move-table/1\", \"rules\": \"desi-move-table\", \"model\": "
      "\"desi\",\n\"positioners\": [\n";
  const auto bad = [&](const std::string& units, const std::string& what) {
    testing::write_text(dir + "/bad.json", head + units + "]}\n");
    FIBERTWIN_EXPECT_THROWS_MESSAGE(read_move_table(dir + "/bad.json"), InputError, what);
  };
  const std::string ok =
      "{\"id\": 1, \"start_deg\": [0, 180], \"nrows\": 1, \"motor_steps_T\": [900], "
      "\"speed_mode_T\": [\"cruise\"], \"motor_steps_P\": [0], \"speed_mode_P\": [\"creep\"], "
      "\"move_time\": [0.1], \"postpause\": [0]},\n";
  bad(ok + "{\"id\": 2, \"start_deg\": [0, 180], \"nrows\": 1, \"motor_steps_T\": [1.5], "
           "\"speed_mode_T\": [\"cruise\"], \"motor_steps_P\": [0], \"speed_mode_P\": "
           "[\"creep\"], \"move_time\": [0.1], \"postpause\": [0]}\n",
      "bad.json:4: field 'positioners[1].motor_steps_T[0]'");
  bad(ok + "{\"id\": 2, \"start_deg\": [0, 180], \"nrows\": 2, \"motor_steps_T\": [1], "
           "\"speed_mode_T\": [\"cruise\"], \"motor_steps_P\": [0], \"speed_mode_P\": "
           "[\"creep\"], \"move_time\": [0.1], \"postpause\": [0]}\n",
      "bad.json:4: field 'positioners[1].motor_steps_T': missing or not an array of nrows (2)");
  bad(ok + "{\"id\": 2, \"start_deg\": [0, 180], \"nrows\": 1, \"motor_steps_T\": [1], "
           "\"speed_mode_T\": [\"fast\"], \"motor_steps_P\": [0], \"speed_mode_P\": "
           "[\"creep\"], \"move_time\": [0.1], \"postpause\": [0]}\n",
      "bad.json:4: field 'positioners[1].speed_mode_T[0]': expected \"cruise\" or \"creep\"");
  bad(ok + "{\"id\": 2, \"start_deg\": [0, 180], \"nrows\": 1, \"motor_steps_T\": [1], "
           "\"speed_mode_T\": [\"creep\"], \"motor_steps_P\": [0], \"speed_mode_P\": "
           "[\"creep\"], \"move_time\": [0.1], \"postpause\": [-5]}\n",
      "bad.json:4: field 'positioners[1].postpause[0]'");
  bad(ok + ok.substr(0, ok.size() - 2) + "\n",
      "bad.json:4: field 'positioners[1].id': duplicate id 1");
  testing::write_text(dir + "/bad.json", "{\"format\": \"fibertwin-points/1\"}");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_move_table(dir + "/bad.json"), InputError, "'format'");
}

}  // namespace
}  // namespace fibertwin
