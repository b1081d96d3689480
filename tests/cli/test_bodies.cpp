// `fibertwin model` (does the envelope contain the 3-D bodies?) and `validate --bodies`.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::run_fibertwin;

TEST(CliBodies, TheModelCommandSaysWhetherTheEnvelopeContainsTheBodies) {
  const std::string dir = testing::temp_dir();
  std::string out;
  EXPECT_EQ(run_fibertwin("model --model desi --report " + dir + "/desi.json", &out), 0) << out;
  EXPECT_NE(out.find("contained: the envelope holds every body"), std::string::npos) << out;
  EXPECT_TRUE(nlohmann::json::parse(testing::read_text(dir + "/desi.json"))["contained"]);
  // MOONS's curve from the lower layer's height to the upper's lies in neither band.
  EXPECT_EQ(run_fibertwin("model --model moons --report " + dir + "/moons.json", &out), 1) << out;
  EXPECT_NE(out.find("beta_arm       shape 2: in no zone"), std::string::npos) << out;
  const auto j = nlohmann::json::parse(testing::read_text(dir + "/moons.json"));
  EXPECT_FALSE(j["contained"]);
  size_t outside = 0;
  for (const auto& b : j["bodies"]) outside += !b["contained"].get<bool>();
  EXPECT_EQ(outside, 1u);
}

TEST(CliBodies, ValidateOnTheBodiesNamesTheLinksOfEveryContact) {
  const std::string dir = testing::temp_dir();
  const std::string field = "--hex 19 --random-targets 2";
  std::string out;
  ASSERT_EQ(run_fibertwin("plan " + field + " --out " + dir + "/t.csv --quiet", &out), 0) << out;
  const int code = run_fibertwin(
      "validate " + field + " --traj " + dir + "/t.csv --bodies --report " + dir + "/v.json", &out);
  EXPECT_TRUE(code == 0 || code == 1) << out;
  const auto j = nlohmann::json::parse(testing::read_text(dir + "/v.json"));
  EXPECT_EQ(j["surfaces"], "bodies");
  ASSERT_TRUE(j.contains("bodies"));
  // The envelope's least clearance at the same poses, beside the bodies': a plan keeps it at
  // least its guard clearance (0.02 mm), less the substeps' interpolation.
  EXPECT_GT(j["bodies"]["envelope_min_clearance_mm"].get<double>(), 0.0);
  EXPECT_NE(out.find("3-D bodies: "), std::string::npos) << out;
  EXPECT_FALSE(j.contains("as_built"));
  for (const char* kind : {"contacts", "near_contacts"})
    for (const auto& c : j[kind]) {
      EXPECT_FALSE(c.contains("layer")) << c;
      EXPECT_NE(c["links"].get<std::string>().find('/'), std::string::npos) << c;
    }
  EXPECT_EQ(code == 1, !j["contacts"].empty()) << out;
  // On the envelope, layers as before.
  ASSERT_EQ(run_fibertwin("validate " + field + " --traj " + dir + "/t.csv --quiet --report " +
                              dir + "/e.json",
                          &out),
            0);
  EXPECT_EQ(nlohmann::json::parse(testing::read_text(dir + "/e.json"))["surfaces"], "envelope");
}

// --guard-bodies: the planner and check see a layer over MOONS's curve, so a field whose plain
// plan crosses two curves in 3-D is planned clear of every body.
TEST(CliBodies, GuardBodiesPlansAMoveTheBodiesSurvive) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("model --guard-bodies", &out), 0) << out;
  EXPECT_NE(out.find("layer beta_arm_z6_7"), std::string::npos) << out;
  EXPECT_NE(out.find("contained: the envelope holds every body"), std::string::npos) << out;
  const std::string field = "--hex 37 --random-targets 3";
  // The plain plan says it does not cover the curve, in its summary and its report.
  ASSERT_EQ(
      run_fibertwin(
          "plan " + field + " --out " + dir + "/plain.csv --report " + dir + "/plain.json", &out),
      0);
  EXPECT_NE(out.find("not all inside its envelope (beta_arm shape 2)"), std::string::npos) << out;
  EXPECT_EQ(
      nlohmann::json::parse(testing::read_text(dir + "/plain.json"))["bodies_outside_envelope"],
      nlohmann::json::array({"beta_arm shape 2"}));
  EXPECT_EQ(run_fibertwin("validate " + field + " --traj " + dir + "/plain.csv --bodies", &out), 1)
      << out;
  EXPECT_NE(out.find("beta_arm/beta_arm"), std::string::npos) << out;
  EXPECT_NE(out.find("plan and check with --guard-bodies"), std::string::npos) << out;
  EXPECT_EQ(run_fibertwin("check --guard-bodies " + field + " --traj " + dir + "/plain.csv", &out),
            1)
      << out;
  EXPECT_NE(out.find("layer beta_arm_z6_7"), std::string::npos) << out;
  ASSERT_EQ(run_fibertwin("plan --guard-bodies " + field + " --out " + dir +
                              "/guarded.csv --quiet --report " + dir + "/guarded.json",
                          &out),
            0)
      << out;
  const auto plan = nlohmann::json::parse(testing::read_text(dir + "/guarded.json"));
  EXPECT_EQ(plan["converged"], plan["feasible_targets"]);
  EXPECT_TRUE(plan["bodies_outside_envelope"].empty()) << plan["bodies_outside_envelope"];
  EXPECT_TRUE(plan["min_clearance_mm"].contains("beta_arm_z6_7")) << plan["min_clearance_mm"];
  EXPECT_EQ(
      run_fibertwin("check --guard-bodies " + field + " --traj " + dir + "/guarded.csv", &out), 0)
      << out;
  EXPECT_EQ(run_fibertwin("validate " + field + " --traj " + dir +
                              "/guarded.csv --bodies --report " + dir + "/v.json",
                          &out),
            0)
      << out;
  EXPECT_TRUE(nlohmann::json::parse(testing::read_text(dir + "/v.json"))["contacts"].empty());
}

TEST(CliBodies, BadBodiesInAModelFileAreNamedAndAModelWithoutBodiesIsRefused) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("model --model moons --quiet", &out), 1);
  // A model file whose alpha arm box is inside out.
  const std::string model =
      testing::read_text(std::string(FIBERTWIN_SOURCE_DIR) + "/models/builtin/moons.json");
  auto j = nlohmann::json::parse(model);
  j["bodies"][1]["shapes"][0]["box"] = {8, -4, -4, 4, 0, 1.8};
  testing::write_text(dir + "/m.json", j.dump());
  EXPECT_EQ(run_fibertwin("model --model " + dir + "/m.json --report " + dir + "/r.json", &out), 3);
  EXPECT_NE(out.find(dir + "/m.json"), std::string::npos) << out;
  EXPECT_NE(out.find("bodies[1].shapes[0].box"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/r.json"));
  // Without bodies, validate --bodies is a usage error and writes nothing.
  j = nlohmann::json::parse(model);
  j.erase("bodies");
  testing::write_text(dir + "/plain.json", j.dump());
  EXPECT_EQ(run_fibertwin("model --model " + dir + "/plain.json", &out), 0) << out;
  EXPECT_NE(out.find("no 3-D bodies"), std::string::npos) << out;
  const std::string field = "--model " + dir + "/plain.json --hex 7 --random-targets 1";
  ASSERT_EQ(run_fibertwin("plan " + field + " --out " + dir + "/t.csv --quiet", &out), 0) << out;
  EXPECT_EQ(run_fibertwin("validate " + field + " --traj " + dir + "/t.csv --bodies --report " +
                              dir + "/v.json",
                          &out),
            2);
  EXPECT_NE(out.find("states no 3-D bodies"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/v.json"));
  EXPECT_EQ(run_fibertwin("plan --guard-bodies " + field + " --out " + dir + "/g.csv", &out), 2);
  EXPECT_NE(out.find("states no bodies"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/g.csv"));
}

}  // namespace
}  // namespace fibertwin
