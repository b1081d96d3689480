// The MOONS 2016 readers on the real files in ../shared/data, and on broken copies of them.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "models/error.h"
#include "scenes/moons.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

#define REQUIRE_SHARED_DATA() \
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping"

const std::string kCfg = "moons/from_Stefano/1006Pos/mpmcfgINSfps_2016_07_25.cfg";

TEST(Moons, The2016ConfigurationHas1051PositionersOnAHexGrid) {
  REQUIRE_SHARED_DATA();
  const Model model = load_model("moons");
  const Layout layout = read_moons_configuration(testing::shared_data(kCfg), model);
  ASSERT_EQ(layout.positioners.size(), 1051u);
  EXPECT_EQ(layout.positioners.front().id, 2);
  EXPECT_NEAR(layout.positioners.front().base.norm(), 25.2587, 1e-4);
  double nearest = 1e9, reach = 0;
  for (const LayoutEntry& e : layout.positioners) {
    EXPECT_TRUE(e.enabled);
    EXPECT_FALSE(e.start.has_value());  // the default fibres are the datum
    reach = std::max(reach, e.base.norm());
    if (e.id != 2) nearest = std::min(nearest, (e.base - layout.positioners.front().base).norm());
  }
  EXPECT_NEAR(nearest, 25.2587, 0.01);
  EXPECT_NEAR(reach, 429.4, 0.1);
}

TEST(Moons, NineFullFieldTargetSetsAreAllReachableWithTheirElbowSide) {
  REQUIRE_SHARED_DATA();
  for (int k = 1; k <= 9; ++k) {
    const Scene scene = testing::moons_2016_scene(k);
    EXPECT_GT(scene.targets.targets.size(), 970u) << "field " << k;
    for (size_t i = 0; i < scene.arms.size(); ++i) {
      if (scene.target_of[i] < 0) continue;
      const Target& t = scene.targets.targets[scene.target_of[i]];
      ASSERT_TRUE(t.parity.has_value());
      EXPECT_TRUE(inverse_kinematics(scene.arms[i], t.position, *t.parity, scene.start[i].alpha))
          << "field " << k << " positioner " << t.id;
    }
  }
}

TEST(Moons, OutputFilesWithoutATargetUseTheSentinel) {
  REQUIRE_SHARED_DATA();
  const Scene scene = testing::moons_2016_scene(1);
  EXPECT_EQ(scene.targets.targets.size(), 1006u);  // 1051 lines, 45 of them r_target = 1e+06
}

TEST(Moons, SoftwareTestCaseFormats) {
  REQUIRE_SHARED_DATA();
  const std::string dir = testing::shared_data(
      "moons/from_Stefano/VLT-TRE-MON-14620-3010 Fibre Positioner Software Test Cases/");
  const Model model = load_model("moons");
  const Layout two = read_moons_configuration(dir + "config_2fp_cases.cfg", model);
  const TargetSet t2 = read_moons_targets(dir + "targets_2fp_case_1.txt", two);
  ASSERT_EQ(t2.targets.size(), 2u);
  EXPECT_EQ(t2.targets[0].id, 14);
  EXPECT_EQ(t2.targets[0].parity, Parity::kR);
  const Layout nineteen = read_moons_configuration(dir + "config_19fp_cases.cfg", model);
  EXPECT_EQ(read_moons_targets(dir + "targets_19fp_case_0.txt", nineteen).targets.size(), 19u);
  const Layout three = read_moons_configuration(dir + "config_3fp_cases.cfg", model);
  const TargetSet t3 = read_moons_targets(dir + "targets_3fp_case_1.txt", three);
  ASSERT_EQ(t3.targets.size(), 3u);
  EXPECT_EQ(t3.targets[0].parity, Parity::kL);  // "1 0": the elbow from the left
}

TEST(Moons, BrokenCopiesGiveLineNumbers) {
  REQUIRE_SHARED_DATA();
  const Model model = load_model("moons");
  const std::string dir = testing::temp_dir();
  std::string cfg = testing::read_text(testing::shared_data(kCfg));
  const size_t at = cfg.find("INS.POS5.RFOCAL");
  ASSERT_NE(at, std::string::npos);
  const size_t value = cfg.find_first_of("0123456789", at + 15);
  cfg.replace(value, 8, "12.3x567");
  testing::write_text(dir + "/broken.cfg", cfg);
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_moons_configuration(dir + "/broken.cfg", model), InputError,
                                  "POS.RFOCAL: expected a finite number, got '12.3x567'");
  const Layout layout = read_moons_configuration(testing::shared_data(kCfg), model);
  testing::write_text(dir + "/t.txt", "25.2587 30 39.5 10.0 0 1 1\n25.2587 30 39.5 10.0\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_moons_targets(dir + "/t.txt", layout), InputError,
                                  "/t.txt:2: expected 5, 6 or 7 whitespace-separated fields");
  testing::write_text(dir + "/t.txt", "25.2587 30 39.5 10.0 1 1 1\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_moons_targets(dir + "/t.txt", layout), InputError,
                                  "/t.txt:1: parity arguments");
  testing::write_text(dir + "/t.txt", "99.0 30 39.5 10.0 0 1 1\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_moons_targets(dir + "/t.txt", layout), InputError,
                                  "/t.txt:1: no positioner of");
  testing::write_text(dir + "/t.txt", "25.2587 30 39.5 10.0 0 1 1\n25.2587 30 39.5 10.0 0 1 1\n");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_moons_targets(dir + "/t.txt", layout), InputError,
                                  "/t.txt:2: a second target");
}

}  // namespace
}  // namespace fibertwin
