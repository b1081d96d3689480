// The model loader is strict (style.md: a silently ignored misspelt key is a wrong plan).
#include <cmath>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/internal/builtin_models.h"
#include "models/model.h"
#include "models/units.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using nlohmann::json;

json builtin_json(const std::string& name) {
  for (const BuiltinModel& b : builtin_models())
    if (b.name == name) return json::parse(b.json);
  return {};
}

json moons_json() {
  return builtin_json("moons");
}

TEST(ModelFiles, EveryBuiltinNumberCitesADeclaredSource) {
  for (const BuiltinModel& b : builtin_models()) {
    const json root = json::parse(b.json);
    std::function<void(const json&, const std::string&)> visit = [&](const json& j,
                                                                     const std::string& path) {
      if (path == "bodies") {  // plain numbers in mm, cited link by link
        for (const json& link : j) EXPECT_TRUE(link.contains("source")) << b.name << ": " << link;
        return;
      }
      if (j.is_number()) ADD_FAILURE() << b.name << ": " << path << " has no source";
      if (j.is_object() && j.contains("value")) {
        EXPECT_TRUE(j.contains("source")) << b.name << ": " << path;
        return;
      }
      if (j.is_object() && path != "sources")
        for (const auto& [k, v] : j.items()) visit(v, path.empty() ? k : path + "." + k);
      if (j.is_array())
        for (size_t i = 0; i < j.size(); ++i) visit(j[i], path + "[" + std::to_string(i) + "]");
    };
    visit(root, "");
    EXPECT_NO_THROW(parse_model(b.json, b.name));
  }
}

TEST(ModelFiles, MoonsReferenceGeometryIsDesignSection3) {
  const Model m = load_model("moons");
  EXPECT_DOUBLE_EQ(m.alpha_length_mm, 8.0);
  EXPECT_DOUBLE_EQ(m.beta_length_mm, 17.0);
  ASSERT_EQ(m.layers.size(), 2u);
  EXPECT_EQ(m.layers[0].name, "upper");
  EXPECT_DOUBLE_EQ(m.layers[0].s0_mm, 13.0);
  EXPECT_DOUBLE_EQ(m.layers[0].s1_mm, 17.0);
  EXPECT_DOUBLE_EQ(m.layers[0].radius_mm, 2.0);
  EXPECT_EQ(m.layers[1].name, "lower");
  EXPECT_DOUBLE_EQ(m.layers[1].s1_mm, 8.25);
  EXPECT_DOUBLE_EQ(m.layers[1].radius_mm, 1.75);
  EXPECT_DOUBLE_EQ(m.min_fiber_separation_mm, 4.0);
  EXPECT_DOUBLE_EQ(m.positioning_tolerance_mm, 0.02);
}

TEST(ModelFiles, SdssvGeometryIsKaijus) {
  // kaiju 065b48f robotGrid.py addRobot: the beta segment ends at 16.2 - (sqrt(2^2 + 0.3^2) -
  // 0.55).
  const double kaiju_segment_end = 16.2 - (std::sqrt(2.0 * 2.0 + 0.3 * 0.3) - 0.55);
  const Model m = load_model("sdssv");
  ASSERT_EQ(m.layers.size(), 1u);
  EXPECT_DOUBLE_EQ(m.layers[0].s0_mm, 0.0);
  EXPECT_NEAR(m.layers[0].s1_mm, kaiju_segment_end, 0.005);
  EXPECT_DOUBLE_EQ(m.layers[0].radius_mm, 2.0);
  EXPECT_DOUBLE_EQ(m.beta.min, 0.0);
  EXPECT_NEAR(m.beta.max, 2 * std::numbers::pi, 1e-12);
  EXPECT_DOUBLE_EQ(m.min_fiber_separation_mm, 0.0);
  EXPECT_DOUBLE_EQ(m.beta_length_mm, 14.965);
  // The side-by-side variant: kaiju's default speed and the metrology fibre, the rest the same.
  const Model k =
      load_model(std::string(FIBERTWIN_SOURCE_DIR) + "/models/examples/sdssv-kaiju.json");
  EXPECT_DOUBLE_EQ(k.beta_length_mm, 14.314);
  EXPECT_NEAR(k.alpha.max_speed, 12.0 * std::numbers::pi / 180, 1e-12);
  EXPECT_EQ(k.layers[0].s1_mm, m.layers[0].s1_mm);
}

TEST(ModelFiles, UnknownKeysAreRejectedWithTheirPath) {
  json j = moons_json();
  j["alpha"]["max_sped_deg_s"] = 3;
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError,
                                  "m.json: key 'alpha.max_sped_deg_s': unknown key");
}

TEST(ModelFiles, DriveDynamicsAreReadAndBounded) {
  const Model moons = parse_model(moons_json().dump(), "m.json");
  ASSERT_TRUE(moons.dynamics);
  EXPECT_NEAR(moons.dynamics->alpha.max_acceleration, 500 * std::numbers::pi / 180, 1e-12);
  EXPECT_DOUBLE_EQ(moons.dynamics->beta.time_constant_s, 0.005);
  json j = moons_json();
  j["dynamics"] = {{"beta_max_acceleration_deg_s2", 0.5}};
  FIBERTWIN_EXPECT_THROWS_MESSAGE(
      parse_model(j.dump(), "m.json"), InputError,
      "m.json: key 'dynamics.beta_max_acceleration_deg_s2': must be 0 (unlimited) or lie in [1, "
      "1e6] deg/s^2");
  j["dynamics"] = {{"alpha_max_acceleration_deg_s2", 2e6}};
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError,
                                  "key 'dynamics.alpha_max_acceleration_deg_s2': must be 0");
  j["dynamics"] = {{"alpha_time_constant_s", 3}};
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError,
                                  "key 'dynamics.alpha_time_constant_s': must lie in [0, 1] s");
  // Absent keys: an immediate, unlimited drive.
  j["dynamics"] = {{"alpha_max_acceleration_deg_s2", 0}};
  const Model m = parse_model(j.dump(), "m.json");
  ASSERT_TRUE(m.dynamics);
  EXPECT_EQ(m.dynamics->beta.max_acceleration, 0);
  EXPECT_EQ(m.dynamics->alpha.time_constant_s, 0);
}

TEST(ModelFiles, MissingAndBadNumbersAreRejected) {
  json j = moons_json();
  j.erase("beta_length_mm");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError,
                                  "key 'beta_length_mm': missing");
  j = moons_json();
  j["alpha"]["min_deg"] = 300;
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError, "alpha.min_deg");
  j = moons_json();
  j["alpha_length_mm"] = "eight";
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError, "expected a number");
  j = moons_json();
  j["alpha_length_mm"] = {{"value", 8.0}, {"source", "nowhere"}};
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError, "is not declared");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model("{not json", "m.json"), InputError, "not valid JSON");
}

TEST(ModelFiles, ArmsInMetresAreCaught) {
  json j = moons_json();
  j["envelope"][0]["radius_mm"] = -1;
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError,
                                  "envelope[0].radius_mm");
  j = moons_json();
  j["beta_length_mm"] = 17000.0;
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(j.dump(), "m.json"), InputError, "millimetres");
}

TEST(ModelFiles, ModelsLoadByNameOrPath) {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/mine.json", moons_json().dump());
  EXPECT_EQ(load_model(dir + "/mine.json").name, "moons");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(load_model(dir + "/absent.json"), InputError,
                                  "built-in models are: moons");
}

TEST(ModelFiles, TheDriveRulesAreReadAndChecked) {
  const Model m = load_model("moons");
  ASSERT_TRUE(m.drive.has_value());
  EXPECT_EQ(m.drive->name, "moons-waveform");
  EXPECT_EQ(m.drive->max_segments, 256);
  const JointDrive beta = joint_drive(m, 1);  // 32000 steps per turn: 250 steps is 22.5 deg/s
  EXPECT_EQ(beta.lo, 66);
  EXPECT_EQ(beta.hi, 250);
  EXPECT_EQ(beta.change, 100);
  const auto edited = [](const char* key, json value) {
    json j = moons_json();
    j["drive"][key] = value;
    return j.dump();
  };
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("min_steps", 300), "m.json"), InputError,
                                  "drive.min_steps");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("max_segments", 2.5), "m.json"), InputError,
                                  "drive.max_segments");
  // Rules under which no speed both starts from rest and keeps the least speed.
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("max_step_change", 20), "m.json"), InputError,
                                  "no speed both starts from rest");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("cadence", 1), "m.json"), InputError,
                                  "drive.cadence");
}

// DESI's firmware numbers, stated at the motor, read at the joint: 9900 RPM through 337.36:1 is
// 176.07 deg/s, a ramp of 673.2 motor degrees 1.995 deg.
TEST(ModelFiles, TheMoveTableRulesAreReadAtTheJoint) {
  const Model m = load_model("desi");
  ASSERT_TRUE(m.drive.has_value());
  EXPECT_EQ(m.drive->kind, DriveRules::Kind::kMoveTable);
  EXPECT_NEAR(m.drive->cruise_speed / kRadPerDeg, 176.0733, 1e-4);
  EXPECT_NEAR(m.drive->ramp / kRadPerDeg, 1.9955, 1e-4);
  EXPECT_NEAR(m.drive->creep_speed / kRadPerDeg, 2.6678, 1e-4);
  EXPECT_EQ(m.drive->max_rows, 50);
  EXPECT_EQ(m.drive->backlash_dir[0], -1);
  EXPECT_TRUE(m.drive->final_creep);
  const auto edited = [](const char* key, json value) {
    json j = builtin_json("desi");
    j["drive"][key] = value;
    return j.dump();
  };
  // A cruise faster than the model lets a joint run: no table of it could pass check.
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("cruise_motor_rpm", 12000), "m.json"),
                                  InputError, "drive.cruise_motor_rpm");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("alpha_backlash_dir", 0), "m.json"),
                                  InputError, "drive.alpha_backlash_dir");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("max_rows", 2.5), "m.json"), InputError,
                                  "drive.max_rows");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("final_creep", 1), "m.json"), InputError,
                                  "drive.final_creep");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(parse_model(edited("kind", "rows"), "m.json"), InputError,
                                  "\"move-table\"");
}

}  // namespace
}  // namespace fibertwin
