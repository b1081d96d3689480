// The driver's waveform from the command line (issue 12 items 1-2): plan --drive, export,
// export --check and --replay, check --motor, and the twin on the replayed waveform.
#include <algorithm>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "scenes/recorded.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::run_fibertwin;

const std::string kField = " --hex 19 --random-targets 2";

TEST(Export, ADrivenPlanBecomesAWaveformThatKeepsEveryRuleAndReplaysCleanly) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(
      run_fibertwin(
          "plan" + kField + " --drive --out " + dir + "/d.csv --report " + dir + "/d.json", &out),
      0)
      << out;
  EXPECT_NE(out.find("drive moons-waveform: 19 / 19"), std::string::npos) << out;
  EXPECT_NE(testing::read_text(dir + "/d.json").find("\"legs\""), std::string::npos);
  ASSERT_EQ(run_fibertwin("check" + kField + " --motor --traj " + dir + "/d.csv", &out), 0) << out;
  EXPECT_NE(out.find("motor rules (moons-waveform): 0 violations"), std::string::npos) << out;
  ASSERT_EQ(
      run_fibertwin("export" + kField + " --traj " + dir + "/d.csv --out " + dir + "/w.json", &out),
      0)
      << out;
  ASSERT_EQ(run_fibertwin("export" + kField + " --check " + dir + "/w.json", &out), 0) << out;
  EXPECT_NE(out.find("OK: every segment keeps the rules"), std::string::npos) << out;
  // Replayed, the waveform is the driven trajectory, which check and the twin pass.
  ASSERT_EQ(run_fibertwin(
                "export" + kField + " --replay " + dir + "/w.json --out " + dir + "/r.csv", &out),
            0)
      << out;
  EXPECT_EQ(testing::read_text(dir + "/r.csv"), testing::read_text(dir + "/d.csv"));
  EXPECT_EQ(run_fibertwin("validate" + kField + " --traj " + dir + "/r.csv", &out), 0) << out;
  ASSERT_EQ(run_fibertwin("export" + kField + " --traj " + dir +
                              "/d.csv --format steps-table "
                              "--out " +
                              dir + "/s.csv",
                          &out),
            0)
      << out;
  EXPECT_EQ(testing::read_text(dir + "/s.csv").rfind("id,motor,t_s,steps\n", 0), 0u);
}

TEST(Export, ABrokenWaveformFailsNamingTheSegmentAndTheRule) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("plan" + kField + " --drive --quiet --out " + dir + "/d.csv"), 0);
  ASSERT_EQ(run_fibertwin("export" + kField + " --quiet --traj " + dir + "/d.csv --out " + dir +
                          "/w.json"),
            0);
  // Positioner 1's first moving alpha segment made 30 steps: below the driver's 62.
  std::string text = testing::read_text(dir + "/w.json");
  const size_t line = text.find("{\"id\": 1,");
  const size_t alpha = text.find("\"alpha\": [", line) + 10;
  size_t first = alpha;
  long segment = 0;
  while (text.compare(first, 2, "0,") == 0) first += 2, ++segment;
  const size_t end = text.find_first_of(",]", first);
  text.replace(first, end - first, "30");
  testing::write_text(dir + "/broken.json", text);
  EXPECT_EQ(run_fibertwin("export" + kField + " --check " + dir + "/broken.json", &out), 1) << out;
  EXPECT_NE(out.find("positioner 1 alpha segment " + std::to_string(segment)), std::string::npos)
      << out;
  EXPECT_NE(out.find("min steps (30, limit 66)"), std::string::npos) << out;
  EXPECT_NE(out.find("FAILED"), std::string::npos) << out;
}

TEST(Export, APlanThatBreaksTheRulesIsNotExported) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("plan" + kField + " --quiet --out " + dir + "/p.csv"), 0);
  EXPECT_EQ(
      run_fibertwin("export" + kField + " --traj " + dir + "/p.csv --out " + dir + "/w.json", &out),
      1)
      << out;
  EXPECT_NE(out.find("segment grid"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/w.json"));
  EXPECT_EQ(run_fibertwin("check" + kField + " --motor --traj " + dir + "/p.csv", &out), 1) << out;
  EXPECT_EQ(run_fibertwin("export --model pfs --hex 7 --random-targets 1 --traj " + dir +
                              "/p.csv --out " + dir + "/w.json",
                          &out),
            2)
      << out;
  EXPECT_NE(out.find("has no drive rule set"), std::string::npos) << out;
}

// SDSS-V's rule set is a point list (models/builtin/sdssv.json): any plan becomes per-joint
// [degrees, seconds] lists within 0.1 deg, far fewer points than samples, that replay to a move
// check and the twin pass, ending where the plan ends.
TEST(Export, AnSdssvPlanBecomesPointListsThatReplayCleanly) {
  const std::string dir = testing::temp_dir();
  const std::string scene = " --model sdssv --hex 19 --random-targets 2";
  std::string out;
  ASSERT_EQ(run_fibertwin("plan" + scene + " --quiet --out " + dir + "/p.csv"), 0);
  ASSERT_EQ(run_fibertwin("check" + scene + " --traj " + dir + "/p.csv", &out), 0) << out;
  const std::string converged = out.substr(out.find("converged"), 40);
  ASSERT_EQ(
      run_fibertwin("export" + scene + " --traj " + dir + "/p.csv --out " + dir + "/t.json", &out),
      0)
      << out;
  EXPECT_NE(out.find("within 0.100 deg"), std::string::npos) << out;
  const std::string text = testing::read_text(dir + "/t.json");
  EXPECT_EQ(text.rfind("{\"format\":\"fibertwin-points/1\"", 0), 0u) << text;
  // Far fewer points than the plan's samples (19 units, 2 joints, hundreds of samples each).
  EXPECT_LT(std::count(text.begin(), text.end(), '['), 19 * 2 * 60);
  ASSERT_EQ(run_fibertwin("export" + scene + " --check " + dir + "/t.json", &out), 0) << out;
  EXPECT_NE(out.find("OK: every point keeps the rules"), std::string::npos) << out;
  ASSERT_EQ(run_fibertwin("export" + scene + " --replay " + dir + "/t.json --out " + dir + "/r.csv",
                          &out),
            0)
      << out;
  ASSERT_EQ(run_fibertwin("check" + scene + " --traj " + dir + "/r.csv", &out), 0) << out;
  EXPECT_NE(out.find(converged), std::string::npos) << out << "\nplan: " << converged;
  EXPECT_EQ(run_fibertwin("validate" + scene + " --traj " + dir + "/r.csv", &out), 0) << out;
  // A segment format is not SDSS-V's, and SDSS-V's plan needs no driven move.
  EXPECT_EQ(run_fibertwin("export" + scene + " --traj " + dir +
                              "/p.csv --format steps-table --out " + dir + "/s.csv",
                          &out),
            2)
      << out;
  EXPECT_EQ(run_fibertwin("plan" + scene + " --drive --out " + dir + "/d.csv", &out), 2) << out;
  EXPECT_NE(out.find("point-list rule set 'sdssv-trajectory'"), std::string::npos) << out;
}

// A rule set with a coarse error cuts corners past neighbours: those units are simplified again,
// closer to the plan, until the lists' move is collision free.
TEST(Export, PointListsThatWouldCollideAreTightenedUntilClear) {
  const std::string dir = testing::temp_dir();
  std::string model = testing::read_text(FIBERTWIN_SOURCE_DIR "/models/builtin/sdssv.json");
  const std::string key = "\"max_error_deg\": {\"value\": 0.1";
  ASSERT_NE(model.find(key), std::string::npos);
  model.replace(model.find(key), key.size(), "\"max_error_deg\": {\"value\": 5");
  testing::write_text(dir + "/coarse.json", model);
  const std::string scene = " --model " + dir + "/coarse.json --hex 19 --random-targets 1";
  std::string out;
  ASSERT_EQ(run_fibertwin("plan" + scene + " --quiet --out " + dir + "/p.csv"), 0);
  ASSERT_EQ(
      run_fibertwin("export" + scene + " --traj " + dir + "/p.csv --out " + dir + "/t.json", &out),
      0)
      << out;
  EXPECT_EQ(out.find("(0 positioners closer"), std::string::npos) << out;
  ASSERT_EQ(run_fibertwin("export" + scene + " --replay " + dir + "/t.json --out " + dir + "/r.csv",
                          &out),
            0)
      << out;
  EXPECT_EQ(run_fibertwin("check" + scene + " --traj " + dir + "/r.csv", &out), 0) << out;
}

TEST(Export, BrokenPointListsFailNamingThePointAndTheRule) {
  const std::string dir = testing::temp_dir();
  const std::string scene = " --model sdssv --hex 7 --random-targets 1";
  std::string out;
  ASSERT_EQ(run_fibertwin("plan" + scene + " --quiet --out " + dir + "/p.csv"), 0);
  ASSERT_EQ(run_fibertwin("export" + scene + " --quiet --traj " + dir + "/p.csv --out " + dir +
                          "/t.json"),
            0);
  // Positioner 1's second alpha point a turn away from its first, a moment later.
  std::string text = testing::read_text(dir + "/t.json");
  const size_t second = text.find("], [", text.find("{\"id\": 1,")) + 4;
  text.replace(second, text.find(',', second) - second, "359.0");
  testing::write_text(dir + "/broken.json", text);
  EXPECT_EQ(run_fibertwin("export" + scene + " --check " + dir + "/broken.json", &out), 1) << out;
  EXPECT_NE(out.find("positioner 1 alpha point 1"), std::string::npos) << out;
  EXPECT_NE(out.find("max speed"), std::string::npos) << out;
  EXPECT_NE(out.find("FAILED"), std::string::npos) << out;
  EXPECT_EQ(
      run_fibertwin("export" + scene + " --replay " + dir + "/broken.json --out " + dir + "/r.csv",
                    &out),
      1)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.csv"));
  // A plan that fails check itself is refused, naming its file, and nothing is written.
  std::string plan = testing::read_text(dir + "/p.csv");
  const size_t row = plan.find('\n', plan.find('\n', plan.find('\n') + 1) + 1) + 1;  // 3rd row
  const size_t alpha = plan.find(',', plan.find(',', row) + 1) + 1;
  plan.replace(alpha, plan.find(',', alpha) - alpha, "170.0");
  testing::write_text(dir + "/jump.csv", plan);
  EXPECT_EQ(run_fibertwin(
                "export" + scene + " --traj " + dir + "/jump.csv --out " + dir + "/j.json", &out),
            1)
      << out;
  EXPECT_NE(out.find("jump.csv: the plan fails check"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/j.json"));
  // A malformed point is named with its line and field.
  text.replace(text.find("[359.0"), 6, "[\"x\"");
  testing::write_text(dir + "/bad.json", text);
  EXPECT_EQ(run_fibertwin("export" + scene + " --check " + dir + "/bad.json", &out), 3) << out;
  EXPECT_NE(out.find("bad.json:3: field 'positioners[0].alpha[1]'"), std::string::npos) << out;
}

}  // namespace
}  // namespace fibertwin

namespace fibertwin {
namespace {

// Every recorded MOONS field small enough for a test (the software test cases, the 20- and
// 60-unit subsets of 2016): driven, every rule kept, the waveform exported and checked, and as
// many targets reached as the recorded plan (the full fields are measured in
// docs/performance.md). Left out of the sanitizer run (tools/test): a minute there.
TEST(Export, RecordedFieldsDriveWithinTheRules) {
  const std::string shared = testing::shared_dir();
  if (shared.empty()) GTEST_SKIP() << "../shared/data is absent";
  const std::string dir = testing::temp_dir();
  int fields = 0;
  for (const std::string& path : list_recorded_fields(FIBERTWIN_SOURCE_DIR "/scenes/fields")) {
    const RecordedField f = read_recorded_field(path);
    const bool small = f.name.rfind("moons-case-", 0) == 0 || f.name == "moons-2016-20pos-2" ||
                       f.name == "moons-2016-60pos-2";
    if (!small || !f.outcome) continue;
    SCOPED_TRACE(f.name);
    const std::string scene = " --layout '" + resolve_field_path(f, f.layout, shared + "/data") +
                              "' --targets '" + resolve_field_path(f, f.targets, shared + "/data") +
                              "'";
    std::string out;
    ASSERT_EQ(run_fibertwin("plan" + scene + " --skip-invalid --drive --out " + dir +
                                "/d.csv --report " + dir + "/d.json",
                            &out),
              0)
        << out;
    // Built in steps: GCC 12 warns (-Wrestrict, falsely) on " " + to_string(n) + "...".
    std::string converged = std::to_string(f.outcome->converged);
    converged.insert(0, 1, ' ');
    converged += " converged";
    EXPECT_NE(out.find(converged), std::string::npos) << out;
    EXPECT_EQ(run_fibertwin("check" + scene + " --motor --traj " + dir + "/d.csv", &out), 0) << out;
    EXPECT_EQ(run_fibertwin("export" + scene + " --traj " + dir + "/d.csv --out " + dir + "/w.json",
                            &out),
              0)
        << out;
    EXPECT_EQ(run_fibertwin("export" + scene + " --check " + dir + "/w.json", &out), 0) << out;
    ++fields;
  }
  EXPECT_GE(fields, 28);
}

// DESI's rule set is a move table (models/builtin/desi.json): any plan becomes per positioner rows
// of motor steps and pauses, within the firmware's rules, whose replay check and the twin pass.
TEST(Export, ADesiPlanBecomesMoveTablesThatReplayCleanly) {
  const std::string dir = testing::temp_dir();
  const std::string scene = " --model desi --hex 37 --random-targets 3";
  std::string out;
  ASSERT_EQ(run_fibertwin("plan" + scene + " --quiet --out " + dir + "/p.csv"), 0);
  ASSERT_EQ(run_fibertwin("check" + scene + " --traj " + dir + "/p.csv", &out), 0) << out;
  const std::string converged = out.substr(out.find("converged"), 40);
  ASSERT_EQ(
      run_fibertwin("export" + scene + " --traj " + dir + "/p.csv --out " + dir + "/t.json", &out),
      0)
      << out;
  EXPECT_NE(out.find("collision free by check"), std::string::npos) << out;
  const std::string text = testing::read_text(dir + "/t.json");
  EXPECT_EQ(text.rfind("{\"format\":\"fibertwin-move-table/1\"", 0), 0u) << text;
  EXPECT_NE(text.find("\"speed_mode_T\": [\""), std::string::npos) << text;
  ASSERT_EQ(run_fibertwin("export" + scene + " --check " + dir + "/t.json", &out), 0) << out;
  EXPECT_NE(out.find("OK: every row keeps the rules"), std::string::npos) << out;
  ASSERT_EQ(run_fibertwin("export" + scene + " --replay " + dir + "/t.json --out " + dir + "/r.csv",
                          &out),
            0)
      << out;
  ASSERT_EQ(run_fibertwin("check" + scene + " --traj " + dir + "/r.csv", &out), 0) << out;
  EXPECT_NE(out.find(converged), std::string::npos) << out << "\nplan: " << converged;
  EXPECT_EQ(run_fibertwin("validate" + scene + " --traj " + dir + "/r.csv", &out), 0) << out;
  // Another rule set's format is not DESI's, and a DESI plan needs no driven move.
  EXPECT_EQ(run_fibertwin("export" + scene + " --traj " + dir + "/p.csv --format points --out " +
                              dir + "/s.json",
                          &out),
            2)
      << out;
  EXPECT_EQ(run_fibertwin("plan" + scene + " --drive --out " + dir + "/d.csv", &out), 2) << out;
  EXPECT_NE(out.find("move-table rule set 'desi-move-table'"), std::string::npos) << out;
}

TEST(Export, ABrokenMoveTableFailsNamingTheRowAndTheRule) {
  const std::string dir = testing::temp_dir();
  const std::string scene = " --model desi --hex 7 --random-targets 1";
  std::string out;
  ASSERT_EQ(run_fibertwin("plan" + scene + " --quiet --out " + dir + "/p.csv"), 0);
  ASSERT_EQ(run_fibertwin("export" + scene + " --quiet --traj " + dir + "/p.csv --out " + dir +
                          "/t.json"),
            0);
  // Positioner 1's first cruise row cut to 10 steps (33 motor degrees): too short to cruise.
  std::string text = testing::read_text(dir + "/t.json");
  const size_t unit = text.find("{\"id\": 1,");
  const size_t modes = text.find("\"speed_mode_T\": [", unit) + 17;
  const size_t cruise =
      std::count(text.begin() + static_cast<long>(modes),
                 text.begin() + static_cast<long>(text.find("\"cruise\"", modes)), ',');
  const size_t steps = text.find("\"motor_steps_T\": [", unit) + 18;
  size_t at = steps;
  for (size_t k = 0; k < cruise; ++k) at = text.find(", ", at) + 2;
  text.replace(at, text.find_first_of(",]", at) - at, "10");
  testing::write_text(dir + "/broken.json", text);
  EXPECT_EQ(run_fibertwin("export" + scene + " --check " + dir + "/broken.json", &out), 1) << out;
  EXPECT_NE(out.find("positioner 1 alpha row " + std::to_string(cruise)), std::string::npos) << out;
  EXPECT_NE(out.find("cruise too short"), std::string::npos) << out;
  EXPECT_NE(out.find("FAILED"), std::string::npos) << out;
  EXPECT_EQ(
      run_fibertwin("export" + scene + " --replay " + dir + "/broken.json --out " + dir + "/r.csv",
                    &out),
      1)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.csv"));
}

// DESI's real focal plane (desimeter's metrology, every unit's calibrated arms and ranges): the
// plan of a full random field becomes move tables within the firmware's rules whose replay is
// collision free. Left out of the sanitizer run (tools/test).
TEST(Export, TheRealDesiFocalPlaneBecomesMoveTables) {
  const std::string desi = testing::shared_data("desi/");
  if (desi.empty()) GTEST_SKIP() << "../shared/data/desi is absent";
  const std::string dir = testing::temp_dir();
  const std::string scene = " --model desi --layout '" + desi +
                            "desimeter/py/desimeter/data/fp-metrology.csv+" + desi +
                            "fpoffline/nb/LinThetaAnalysis/calib-20260303.csv' --random-targets 1";
  std::string out;
  ASSERT_EQ(run_fibertwin("plan" + scene + " --threads 2 --quiet --out " + dir + "/p.csv"), 0);
  // The export checks the replay itself, every layer widened by what the firmware's motion may
  // stray between its samples (the replay through check is the small fields' test above).
  ASSERT_EQ(
      run_fibertwin("export" + scene + " --traj " + dir + "/p.csv --out " + dir + "/t.json", &out),
      0)
      << out;
  EXPECT_NE(out.find("5000 positioners"), std::string::npos) << out;
  EXPECT_NE(out.find("collision free by check"), std::string::npos) << out;
  EXPECT_EQ(run_fibertwin("export" + scene + " --check " + dir + "/t.json", &out), 0) << out;
}

}  // namespace
}  // namespace fibertwin
