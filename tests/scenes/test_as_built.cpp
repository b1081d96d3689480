// As-built units (scenes/as_built.h): the file, a measured layout, the draws.
#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "models/error.h"
#include "models/units.h"
#include "scenes/as_built.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

Scene three_units() {
  return testing::moons_scene({testing::layout_entry(1, Vec2(0, 0)),
                               testing::layout_entry(2, Vec2(25.2587, 0)),
                               testing::layout_entry(3, Vec2(12.63, 21.87))});
}

TEST(AsBuilt, ReadsDeviationsByIdAndLeavesTheOthersNominal) {
  const Scene s = three_units();
  const std::string path = testing::temp_dir() + "/built.csv";
  testing::write_text(
      path,
      "# as built\nid,dx_mm,alpha_offset_deg,beta_backlash_deg,beta_length_delta_mm\n"
      "3,0.02,-0.05,0.1,\n1,,0.5,,-0.01\n");
  const Build b = read_build(path, s);
  ASSERT_EQ(b.units.size(), 3u);
  EXPECT_DOUBLE_EQ(b.units[2].base_offset.x(), 0.02);
  EXPECT_DOUBLE_EQ(b.units[2].alpha_offset, -0.05 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(b.units[2].beta_backlash, 0.1 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(b.units[2].beta_length_delta_mm, 0);
  EXPECT_DOUBLE_EQ(b.units[0].alpha_offset, 0.5 * kRadPerDeg);
  EXPECT_DOUBLE_EQ(b.units[0].beta_length_delta_mm, -0.01);
  EXPECT_EQ(b.units[1], UnitBuild{});
  EXPECT_FALSE(b.nominal());
  EXPECT_TRUE(nominal_build(s).nominal());
  const std::vector<Arm> arms = built_arms(s, b);
  EXPECT_DOUBLE_EQ(arms[2].base.x(), s.arms[2].base.x() + 0.02);
  EXPECT_DOUBLE_EQ(arms[0].l2, s.arms[0].l2 - 0.01);
  EXPECT_DOUBLE_EQ(arms[1].l1, s.arms[1].l1);
}

TEST(AsBuilt, RefusesBadFilesNamingTheLineAndColumn) {
  const Scene s = three_units();
  const std::string dir = testing::temp_dir();
  auto refused = [&](const std::string& text, const std::string& expected) {
    const std::string path = dir + "/bad.csv";
    testing::write_text(path, text);
    FIBERTWIN_EXPECT_THROWS_MESSAGE(read_build(path, s), InputError, expected);
  };
  refused("id,dx_mm\n1,0.01\n1,0.02\n", "bad.csv:3: column 'id': positioner 1 again");
  refused("id,dx_mm\n7,0.01\n", "bad.csv:2: column 'id': no positioner 7");
  refused("id,dx_mm\n2,25\n", "bad.csv:2: positioner 2: the base offset dx of 25");
  refused("id,alpha_offset_deg\n2,0.1rad\n", "bad.csv:2");
  refused("id,beta_backlash_deg\n2,-0.1\n", "the beta backlash of -0.1");
  refused("id,beta_offset_deg\n2,5\n", "expected [-2, 2] degrees");
  refused("id,x_mm,y_mm\n2,0,0\n", "no as-built column");
}

TEST(AsBuilt, AMeasuredLayoutGivesEachUnitsDifference) {
  const Scene s = three_units();
  Layout measured;
  measured.origin = "measured.csv";
  LayoutEntry unit =
      testing::layout_entry(2, Vec2(25.2687, -0.01), std::nullopt, true, 0.2 * kRadPerDeg, 4);
  unit.arm.beta_length = 17.03;
  measured.positioners.push_back(unit);
  const Build b = build_from_layout(measured, s);
  EXPECT_NEAR(b.units[1].base_offset.x(), 0.01, 1e-12);
  EXPECT_NEAR(b.units[1].base_offset.y(), -0.01, 1e-12);
  EXPECT_NEAR(b.units[1].beta_length_delta_mm, 0.03, 1e-12);
  EXPECT_NEAR(b.units[1].alpha_offset, 0.2 * kRadPerDeg, 1e-15);
  EXPECT_EQ(b.units[0], UnitBuild{});
  measured.positioners[0].id = 9;
  FIBERTWIN_EXPECT_THROWS_MESSAGE(build_from_layout(measured, s), InputError,
                                  "measured.csv:4: no positioner 9");
}

TEST(AsBuilt, DrawsDependOnSeedTrialAndUnitOnly) {
  const Scene s = testing::hex_scene(37, 1);
  BuildSpread spread;
  spread.base_sd_mm = 0.01;
  spread.alpha_offset_sd = 0.05 * kRadPerDeg;
  spread.beta_backlash_max = 0.1 * kRadPerDeg;
  const Build base = nominal_build(s);
  const Build a = sample_build(s, base, spread, 7, 3), again = sample_build(s, base, spread, 7, 3);
  const Build other_trial = sample_build(s, base, spread, 7, 4);
  const Build other_seed = sample_build(s, base, spread, 8, 3);
  int differ_trial = 0, differ_seed = 0;
  double sum2 = 0;
  for (size_t i = 0; i < s.arms.size(); ++i) {
    EXPECT_EQ(a.units[i], again.units[i]);
    differ_trial += !(a.units[i] == other_trial.units[i]);
    differ_seed += !(a.units[i] == other_seed.units[i]);
    EXPECT_EQ(a.units[i].alpha_length_delta_mm, 0);  // no spread given: no draw
    EXPECT_GE(a.units[i].beta_backlash, 0);
    EXPECT_LE(a.units[i].beta_backlash, 0.1 * kRadPerDeg);
    EXPECT_LE(std::abs(a.units[i].base_offset.x()), 0.04 + 1e-15);  // cut at four sd
    sum2 += a.units[i].alpha_offset * a.units[i].alpha_offset;
  }
  EXPECT_EQ(differ_trial, 37);
  EXPECT_EQ(differ_seed, 37);
  // The draws have the spread asked for (37 units: within a factor of two).
  const double sd = std::sqrt(sum2 / 37) / (0.05 * kRadPerDeg);
  EXPECT_GT(sd, 0.5);
  EXPECT_LT(sd, 2.0);
  // A unit's draw does not depend on the other units: the same unit in a smaller field.
  Scene fewer = s;
  fewer.arms.resize(5);
  fewer.layout.positioners.resize(5);
  const Build b = sample_build(fewer, nominal_build(fewer), spread, 7, 3);
  for (size_t i = 0; i < 5; ++i) EXPECT_EQ(b.units[i], a.units[i]);
}

TEST(AsBuilt, ModelsStateTheirSpreadWithSources) {
  const Model moons = load_model("moons");
  ASSERT_TRUE(moons.as_built);
  EXPECT_GT(moons.as_built->alpha_offset_sd, 0);
  const Model desi = load_model("desi");
  ASSERT_TRUE(desi.as_built);
  EXPECT_DOUBLE_EQ(desi.as_built->alpha_length_sd_mm, 0.04);
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/spread.json",
                      R"({"format": "fibertwin-build-spread/1", "sources": {"shop": "our shop"},
                          "as_built": {"base_sd_mm": {"value": 0.02, "source": "shop"},
                                       "beta_backlash_max_deg": 0.3}})");
  const BuildSpread sp = load_build_spread(dir + "/spread.json");
  EXPECT_DOUBLE_EQ(sp.base_sd_mm, 0.02);
  EXPECT_DOUBLE_EQ(sp.beta_backlash_max, 0.3 * kRadPerDeg);
  EXPECT_EQ(sp.alpha_offset_sd, 0);
  testing::write_text(dir + "/bad.json",
                      R"({"format": "fibertwin-build-spread/1", "as_built": {"base_sd_mm": 3}})");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(load_build_spread(dir + "/bad.json"), InputError,
                                  "key 'as_built.base_sd_mm': must lie in [0, 1] mm");
  testing::write_text(dir + "/typo.json",
                      R"({"format": "fibertwin-build-spread/1", "as_built": {"base_sd": 0.1}})");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(load_build_spread(dir + "/typo.json"), InputError,
                                  "as_built.base_sd': unknown key");
}

}  // namespace
}  // namespace fibertwin
