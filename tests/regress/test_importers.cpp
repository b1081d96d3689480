// The SDSS-V, DESI, Yanny and MOONS importers on the real files in ../shared/data, and on broken
// copies of them (made in a temporary folder at test time, never in the repository).
#include <filesystem>
#include <regex>

#include <gtest/gtest.h>

#include "models/error.h"
#include "scenes/desi.h"
#include "scenes/moons.h"
#include "scenes/sdssv.h"
#include "scenes/yanny.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

#define REQUIRE_SHARED_DATA() \
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping"

const std::string kApo = "sdssv/fps_calibrations/apo/wok_calibs/sloanFlatCMM/";
const std::string kConf = "sdssv/jaeger/tests_data/confSummary-test.par";
const std::string kMetrology = "desi/desimeter/py/desimeter/data/fp-metrology.csv";
const std::string kCalib = "desi/fpoffline/nb/LinThetaAnalysis/calib-20260303.csv";

// `text` with the first match of `pattern` replaced, so that a broken copy differs in one place.
std::string break_once(const std::string& text, const std::string& pattern, const std::string& by) {
  return std::regex_replace(text, std::regex(pattern), by, std::regex_constants::format_first_only);
}

TEST(Yanny, ReadsTheRealConfigurationSummary) {
  REQUIRE_SHARED_DATA();
  const YannyFile y = read_yanny(testing::shared_data(kConf));
  EXPECT_EQ(y.keywords.at("configuration_id"), "26");
  EXPECT_EQ(y.keywords.at("observatory"), "APO");
  const YannyTable& fm = y.table("FIBERMAP");
  ASSERT_EQ(fm.rows.size(), 1500u);
  const int type = fm.member(y.origin, "fiberType"), assigned = fm.member(y.origin, "assigned");
  int boss = 0, apogee = 0;
  for (const YannyRow& r : fm.rows) {
    boss += r.cells[type] == "BOSS" && r.cells[assigned] == "1";
    apogee += r.cells[type] == "APOGEE" && r.cells[assigned] == "1";
  }
  EXPECT_EQ(boss, 492);
  EXPECT_EQ(apogee, 8);
  // mag[5] is one braced value, an empty string one value.
  EXPECT_EQ(fm.rows[0].cells[fm.member(y.origin, "mag")].front(), '{');
}

TEST(Yanny, ReadsThePlugPlates) {
  REQUIRE_SHARED_DATA();
  for (const auto& [plate, holes, objects] :
       {std::tuple{"12377", 336, 300}, std::tuple{"15017", 835, 800}}) {
    const YannyFile y = read_yanny(
        testing::shared_data(std::string("sdssv/coordio/tests/plPlugMapP-") + plate + ".par"));
    const YannyTable& pm = y.table("PLUGMAPOBJ");
    EXPECT_EQ(static_cast<int>(pm.rows.size()), holes) << plate;
    const int type = pm.member(y.origin, "holeType");
    int n = 0;
    for (const YannyRow& r : pm.rows) n += r.cells[type] == "OBJECT";
    EXPECT_EQ(n, objects) << plate;
  }
}

TEST(Yanny, BrokenCopiesNameTheLine) {
  REQUIRE_SHARED_DATA();
  const std::string text = testing::read_text(testing::shared_data(kConf));
  // A FIBERMAP row with one value missing (the first row's holeId dropped).
  const std::string short_row = break_once(text, "FIBERMAP 3 R-1C14 APOGEE", "FIBERMAP 3 APOGEE");
  const long line =
      1 + std::count(text.begin(), text.begin() + static_cast<long>(text.find("FIBERMAP 3 R-1C14")),
                     '\n');
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_yanny(short_row, "conf.par"), InputError,
                                  "conf.par:" + std::to_string(line) + ": FIBERMAP row: expected");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_yanny(break_once(text, "\\} FIBERMAP;", ""), "conf.par"),
                                  InputError, "is never closed");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_yanny("a 1\nb \"open\n", "x.par"), InputError,
                                  "x.par:2: unterminated string");
  // A bad number in a member the importer reads.
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/conf.par", break_once(text, "-16.52309413812584 196.77864 89.31218",
                                                    "-16.52309413812584 196.77864 beta?"));
  const Layout layout = read_sdssv_layout(testing::shared_data(kApo + "positionerTable.csv"));
  const Model model = load_model("sdssv");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_sdssv_targets(dir + "/conf.par", layout, &model), InputError,
                                  "FIBERMAP.beta: expected a finite number, got 'beta?'");
}

TEST(Sdssv, RobotsJoinTheirHolesAndFiducialsAreObstacles) {
  REQUIRE_SHARED_DATA();
  const Layout layout = read_sdssv_layout(testing::shared_data(kApo + "positionerTable.csv"));
  int robots = 0, fiducials = 0;
  for (const LayoutEntry& e : layout.positioners) {
    if (e.enabled) {
      ++robots;
      ASSERT_TRUE(e.arm.alpha_length.has_value());
      EXPECT_GT(*e.arm.alpha_length, 7.28);
      EXPECT_LT(*e.arm.alpha_length, 7.49);
    } else {
      ++fiducials;
      EXPECT_GE(e.id, kSdssvFiducialId);
      ASSERT_TRUE(e.obstacle_radius.has_value());  // a disc, not a folded robot
      EXPECT_EQ(*e.obstacle_radius, kSdssvFiducialRadiusMm);
    }
  }
  EXPECT_EQ(robots, 500);
  EXPECT_EQ(fiducials, 60);
  // Robot 3 sits in hole R-1C14 at (11.2, -19.399) plus its (dx, dy) in the hole frame.
  for (const LayoutEntry& e : layout.positioners) {
    if (e.id == 3) {
      EXPECT_NEAR((e.base - Vec2(11.2, -19.399)).norm(), 0.184, 0.01);
    }
  }
  const Model model = load_model("sdssv");
  const TargetSet conf = read_sdssv_targets(testing::shared_data(kConf), layout, &model);
  // 39 of the 500 are dropped: robots absent from the current calibration (a model with a
  // minimum separation also drops targets closer than it to an earlier one; SDSS-V has none, and
  // with the former 4 mm a 40th went).
  EXPECT_EQ(conf.targets.size(), 461u);
}

TEST(Sdssv, KaijusTablesWithAnUnnamedIndexColumnLoadToo) {
  // kaiju/etc holds older pandas dumps: an unnamed first column in every table (and an "index"
  // column of its own in fiducialCoords). Found while seeding fuzz_sdssv_layout.
  REQUIRE_SHARED_DATA();
  const Layout layout =
      read_sdssv_layout(testing::shared_data("sdssv/kaiju/etc/positionerTable.csv"));
  int robots = 0, fiducials = 0;
  for (const LayoutEntry& e : layout.positioners) (e.enabled ? robots : fiducials) += 1;
  EXPECT_EQ(robots, 500);
  EXPECT_EQ(fiducials, 60);
}

TEST(Sdssv, BrokenPositionerTableNamesTheLine) {
  REQUIRE_SHARED_DATA();
  const std::string dir = testing::temp_dir();
  std::filesystem::copy_file(testing::shared_data(kApo + "wokCoords.csv"), dir + "/wokCoords.csv");
  const std::string table = testing::read_text(testing::shared_data(kApo + "positionerTable.csv"));
  testing::write_text(dir + "/positionerTable.csv", break_once(table, "R\\+7C7", "R+99C7"));
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_sdssv_layout(dir + "/positionerTable.csv"), InputError,
                                  "positionerTable.csv:3: holeID 'R+99C7' is not in");
  testing::write_text(dir + "/positionerTable.csv",
                      break_once(table, "7\\.39101267553251", "seven"));
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_sdssv_layout(dir + "/positionerTable.csv"), InputError,
                                  "positionerTable.csv:2:");
}

TEST(Desi, MetrologyWithCalibrationGivesPerUnitArms) {
  REQUIRE_SHARED_DATA();
  const Layout nominal = read_desi_layout(testing::shared_data(kMetrology), "");
  EXPECT_EQ(nominal.positioners.size(), 5000u);
  const Layout layout =
      read_desi_layout(testing::shared_data(kMetrology), testing::shared_data(kCalib));
  ASSERT_EQ(layout.positioners.size(), 5000u);
  int disabled = 0, calibrated = 0;
  for (const LayoutEntry& e : layout.positioners) {
    disabled += !e.enabled;
    if (!e.arm.alpha_length) continue;
    ++calibrated;
    EXPECT_GE(*e.arm.alpha_length, 2.1);
    EXPECT_LE(*e.arm.alpha_length, 3.95);
    EXPECT_LT(*e.arm.beta_min, *e.arm.beta_max);
  }
  EXPECT_GT(calibrated, 4900);
  EXPECT_GT(disabled, 300);  // 391 rows are non-functional; the newest row per location counts
  EXPECT_LT(disabled, 400);
  // Through the generic dispatch, as `--layout metrology+calibration`.
  const Model model = load_model("desi");
  EXPECT_EQ(
      read_any_layout(testing::shared_data(kMetrology) + "+" + testing::shared_data(kCalib), model)
          .positioners.size(),
      5000u);
}

TEST(Desi, BrokenCopiesNameTheLine) {
  REQUIRE_SHARED_DATA();
  const std::string dir = testing::temp_dir();
  const std::string calib = testing::read_text(testing::shared_data(kCalib));
  testing::write_text(dir + "/calib.csv", break_once(calib, "3\\.02006323950448", "3.0.2"));
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      read_desi_layout(testing::shared_data(kMetrology), dir + "/calib.csv"), InputError,
      "calib.csv:2:");
  const std::string metrology = testing::read_text(testing::shared_data(kMetrology));
  testing::write_text(dir + "/fp-metrology.csv", break_once(metrology, "DEVICE_TYPE", "KIND"));
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_desi_layout(dir + "/fp-metrology.csv", ""), InputError,
                                  "DEVICE_TYPE");
}

TEST(MoonsConfiguration, BrokenCopyNamesTheLine) {
  REQUIRE_SHARED_DATA();
  const std::string cfg = testing::read_text(
      testing::shared_data("moons/from_Stefano/1006Pos/mpmcfgINSfps_2016_07_25.cfg"));
  const size_t at = cfg.find("INS.POS2.RFOCAL");
  ASSERT_NE(at, std::string::npos);
  const long line = 1 + std::count(cfg.begin(), cfg.begin() + static_cast<long>(at), '\n');
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/broken.cfg",
                      break_once(cfg, "(INS\\.POS2\\.RFOCAL\\s+)[^;\\s]+", "$1twenty"));
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      read_moons_configuration(dir + "/broken.cfg", load_model("moons")), InputError,
      "broken.cfg:" + std::to_string(line) + ": POS.RFOCAL: expected a finite number");
}

TEST(LayoutOverrides, ColumnsBecomeTheArmAndBadValuesNameTheLine) {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/l.csv",
                      "id,x_mm,y_mm,alpha_length_mm,beta_length_mm,alpha_min_deg,alpha_max_deg,"
                      "beta_min_deg,beta_max_deg\n"
                      "1,0,0,7.5,16.5,-170,170,,\n2,50,0,,,,,,\n");
  testing::write_text(dir + "/t.csv", "id,x_mm,y_mm\n");
  const Scene s =
      make_scene(load_model("moons"), read_layout(dir + "/l.csv"), read_targets(dir + "/t.csv"));
  EXPECT_DOUBLE_EQ(s.arms[0].l1, 7.5);
  EXPECT_DOUBLE_EQ(s.arms[0].l2, 16.5);
  EXPECT_NEAR(s.arms[0].alpha.max * 180 / 3.141592653589793, 170, 1e-9);
  EXPECT_DOUBLE_EQ(s.arms[1].l1, 8.0);  // the model's value
  testing::write_text(dir + "/bad.csv",
                      "id,x_mm,y_mm,beta_min_deg,beta_max_deg\n1,0,0,0,0\n2,50,0,,\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      make_scene(load_model("moons"), read_layout(dir + "/bad.csv"), read_targets(dir + "/t.csv")),
      InputError, "bad.csv:2: positioner 1: beta range");
  testing::write_text(dir + "/bad.csv", "id,x_mm,y_mm,alpha_length_mm\n1,0,0,-8\n2,50,0,8\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      make_scene(load_model("moons"), read_layout(dir + "/bad.csv"), read_targets(dir + "/t.csv")),
      InputError, "bad.csv:2: positioner 1: alpha_length_mm");
}

}  // namespace
}  // namespace fibertwin
