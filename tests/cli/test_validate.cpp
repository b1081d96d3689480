// `fibertwin validate` on units as built (a listed build, the Monte Carlo, bad input) and on
// drives with the model's dynamics.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::run_fibertwin;

// A field of `scene` planned into `dir`/`name`: the scene flags and the trajectory's, for
// validate.
std::string planned_field(const std::string& dir,
                          const std::string& scene = "--hex 19 --random-targets 2",
                          const std::string& name = "t.csv") {
  std::string out;
  EXPECT_EQ(run_fibertwin("plan " + scene + " --out " + dir + "/" + name + " --quiet", &out), 0)
      << out;
  return scene + " --traj " + dir + "/" + name;
}

// An SDSS-V field: its model states neither an as-built spread nor drive dynamics.
std::string planned_sdssv_field(const std::string& dir) {
  return planned_field(dir, "--model sdssv --hex 7 --random-targets 1", "s.csv");
}

TEST(CliAsBuilt, ReplaysAListedBuildAndReportsItsMargins) {
  const std::string dir = testing::temp_dir();
  const std::string field = planned_field(dir);
  testing::write_text(dir + "/b.csv", "id,alpha_offset_deg,beta_backlash_deg\n3,0.2,0.05\n");
  std::string out;
  const int code = run_fibertwin(
      "validate " + field + " --as-built " + dir + "/b.csv --report " + dir + "/v.json", &out);
  EXPECT_TRUE(code == 0 || code == 1) << out;
  EXPECT_NE(out.find("as built: min clearance"), std::string::npos) << out;
  const auto j = nlohmann::json::parse(testing::read_text(dir + "/v.json"));
  ASSERT_TRUE(j.contains("as_built")) << j.dump();
  // 0.2 deg of alpha moves unit 3's fiber by up to 0.2 deg x 25 mm.
  EXPECT_GT(j["as_built"]["max_fiber_offset_mm"].get<double>(), 0.02);
  EXPECT_LT(j["as_built"]["max_fiber_offset_mm"].get<double>(), 0.2 * 25 * 3.1416 / 180 + 0.01);
  EXPECT_FALSE(j["as_built"]["tightest_pairs"].empty());
  // Without a build, no as-built section.
  ASSERT_EQ(run_fibertwin("validate " + field + " --quiet --report " + dir + "/n.json", &out), 0);
  EXPECT_FALSE(nlohmann::json::parse(testing::read_text(dir + "/n.json")).contains("as_built"));
}

TEST(CliAsBuilt, TheMonteCarloIsTheSameForAnyThreadCount) {
  const std::string dir = testing::temp_dir();
  const std::string field = planned_field(dir);
  // A spread far wider than MOONS's, so that some builds touch.
  testing::write_text(dir + "/s.json", R"({"format": "fibertwin-build-spread/1",
      "as_built": {"alpha_offset_sd_deg": 0.3, "beta_offset_sd_deg": 0.3}})");
  std::string out;
  const std::string run = "validate " + field + " --trials 4 --seed 3 --build-spread " + dir +
                          "/s.json --report " + dir;
  const int one = run_fibertwin(run + "/one.json --threads 1", &out);
  EXPECT_TRUE(one == 0 || one == 1) << out;
  EXPECT_NE(out.find("recommended guard clearance"), std::string::npos) << out;
  EXPECT_EQ(run_fibertwin(run + "/two.json --threads 2 --quiet", &out), one) << out;
  EXPECT_EQ(testing::read_text(dir + "/one.json"), testing::read_text(dir + "/two.json"));
  const auto j = nlohmann::json::parse(testing::read_text(dir + "/one.json"));
  EXPECT_EQ(j["rows"].size(), 4u);
  EXPECT_EQ(j["trials_in_contact"].get<int>() > 0, one == 1);
  EXPECT_GT(j["recommended_clearance_mm"].get<double>(), 0);
  EXPECT_DOUBLE_EQ(j["spread"]["alpha_offset_sd_deg"].get<double>(), 0.3);
  // The model's own spread when no file is given.
  ASSERT_TRUE(
      run_fibertwin("validate " + field + " --trials 1 --quiet --report " + dir + "/m.json") <= 1);
  EXPECT_DOUBLE_EQ(
      nlohmann::json::parse(testing::read_text(dir + "/m.json"))["spread"]["alpha_offset_sd_deg"]
          .get<double>(),
      0.01);
}

TEST(CliAsBuilt, BadInputNamesTheFileAndWritesNoReport) {
  const std::string dir = testing::temp_dir();
  const std::string field = planned_field(dir);
  std::string out;
  testing::write_text(dir + "/b.csv", "id,dx_mm\n3,0.01\n99,0.01\n");
  EXPECT_EQ(
      run_fibertwin(
          "validate " + field + " --as-built " + dir + "/b.csv --report " + dir + "/v.json", &out),
      3);
  EXPECT_NE(out.find("b.csv:3: column 'id': no positioner 99"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/v.json"));
  testing::write_text(dir + "/s.json", R"({"format": "fibertwin-build-spread/1",
      "as_built": {"alpha_offset_sd_deg": 30}})");
  EXPECT_EQ(
      run_fibertwin("validate " + field + " --trials 2 --build-spread " + dir + "/s.json", &out),
      3);
  EXPECT_NE(out.find("s.json: key 'as_built.alpha_offset_sd_deg': must lie in [0, 2] degrees"),
            std::string::npos)
      << out;
  EXPECT_EQ(run_fibertwin("validate " + field + " --build-spread " + dir + "/s.json", &out), 2);
  EXPECT_NE(out.find("give --trials"), std::string::npos) << out;
  // A model that states no spread.
  EXPECT_EQ(run_fibertwin("validate " + planned_sdssv_field(dir) + " --trials 2", &out), 2);
  EXPECT_NE(out.find("states no as_built spread"), std::string::npos) << out;
}

TEST(CliDynamics, ValidatesOnTheModelsDrivesAndRefusesAModelWithout) {
  const std::string dir = testing::temp_dir();
  const std::string field = planned_field(dir);
  std::string out;
  const int code =
      run_fibertwin("validate " + field + " --dynamics --report " + dir + "/d.json", &out);
  EXPECT_TRUE(code == 0 || code == 1) << out;
  EXPECT_NE(out.find("drives with the model's dynamics: the largest lag"), std::string::npos)
      << out;
  const auto j = nlohmann::json::parse(testing::read_text(dir + "/d.json"));
  EXPECT_EQ(j["drives"], "dynamics");
  EXPECT_GT(j["dynamics"]["max_lag_deg"].get<double>(), 0);
  EXPECT_EQ(j["dynamics"]["most_lagging"].size(), 10u);
  EXPECT_EQ(run_fibertwin("validate " + planned_sdssv_field(dir) + " --dynamics", &out), 2);
  EXPECT_NE(out.find("validate --dynamics: the model 'sdssv' states no drive dynamics"),
            std::string::npos)
      << out;
  EXPECT_EQ(run_fibertwin("twin --model sdssv --hex 7 --random-targets 1 --dynamics", &out), 2);
  EXPECT_NE(out.find("twin --dynamics"), std::string::npos) << out;
}

}  // namespace
}  // namespace fibertwin
