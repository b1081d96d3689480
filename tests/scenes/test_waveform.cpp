// Motor waveforms (issue 12 item 2): every rule of the rule set caught and named with its
// positioner, joint and segment; the file read back as written; bad files named.
#include <gtest/gtest.h>

#include "models/drive.h"
#include "models/error.h"
#include "scenes/point_paths.h"
#include "scenes/waveform.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

// One MOONS positioner whose alpha runs `steps` (beta holds).
Waveform one_unit(const Model& m, std::vector<int> steps) {
  Waveform w;
  w.rules = m.drive->name;
  w.model = m.name;
  w.segment_s = m.drive->segment_s;
  w.steps_per_rev[0] = m.drive->alpha_steps_per_rev;
  w.steps_per_rev[1] = m.drive->beta_steps_per_rev;
  Waveform::Unit u;
  u.id = 7;
  u.start = {90 * kRadPerDeg, 180 * kRadPerDeg};
  u.steps[1].assign(steps.size(), 0);
  u.steps[0] = std::move(steps);
  w.units.push_back(u);
  return w;
}

std::vector<std::string> rules_broken(const Model& m, std::vector<int> steps) {
  std::vector<std::string> out;
  for (const WaveformViolation& v : waveform_violations(m, one_unit(m, std::move(steps))))
    out.push_back(std::to_string(v.segment) + " " + v.rule);
  return out;
}

TEST(Waveform, EveryRuleIsCaughtAtItsSegment) {
  const Model m = load_model("moons");  // alpha: 66..250 steps, change 100
  using V = std::vector<std::string>;
  EXPECT_EQ(rules_broken(m, {100, 200, 250, 150, 66, 0}), V{});
  EXPECT_EQ(rules_broken(m, {100, 40, 0}), V{"1 min steps"});
  EXPECT_EQ(rules_broken(m, {100, 64, 0}), V{"1 min speed"});  // the driver takes 62, alpha 66
  EXPECT_EQ(rules_broken(m, {100, 200, 260, 160, 66}), (V{"2 max steps"}));
  EXPECT_EQ(rules_broken(m, {100, 250, 150, 66}), (V{"1 step change"}));
  EXPECT_EQ(rules_broken(m, {150, 66}), (V{"0 step change"}));   // from rest
  EXPECT_EQ(rules_broken(m, {100, 200}), (V{"2 step change"}));  // and to rest at the end
  EXPECT_EQ(rules_broken(m, {80, -80, 0}), (V{"1 reversal without a stop"}));
  EXPECT_EQ(rules_broken(m, {80, 0, -80}), V{});
  EXPECT_EQ(rules_broken(m, std::vector<int>(257, 0)), V{"256 too many segments"});
  const std::vector<WaveformViolation> v = waveform_violations(m, one_unit(m, {100, 40, 0}));
  ASSERT_EQ(v.size(), 1u);
  EXPECT_EQ(v[0].message(), "positioner 7 alpha segment 1 (t 0.125 s): min steps (40, limit 66)");
}

TEST(Waveform, AnotherRuleSetIsOneViolation) {
  const Model m = load_model("moons");
  Waveform w = one_unit(m, {100, 0});
  w.steps_per_rev[1] = 1000;
  const std::vector<WaveformViolation> v = waveform_violations(m, w);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].rule.find("rule set"), std::string::npos);
}

TEST(Waveform, WrittenAndReadBack) {
  const Model m = load_model("moons");
  const Waveform w = one_unit(m, {100, 200, 250, 150, 66, 0});
  const std::string path = testing::temp_dir() + "/w.json";
  write_waveform(path, w, WaveformFormat::kMoons);
  const Waveform r = read_waveform(path);
  ASSERT_EQ(r.units.size(), 1u);
  EXPECT_EQ(r.units[0].steps[0], w.units[0].steps[0]);
  EXPECT_EQ(r.units[0].steps[1], w.units[0].steps[1]);
  EXPECT_EQ(r.units[0].start, w.units[0].start);
  EXPECT_EQ(r.rules, "moons-waveform");
  const std::string table = testing::temp_dir() + "/w.csv";
  write_waveform(table, w, WaveformFormat::kStepsTable);
  EXPECT_EQ(testing::read_text(table).substr(0, 43),
            "id,motor,t_s,steps\n7,alpha,0.000000,100\n7,a");
}

TEST(Waveform, ABadFileIsNamedWithItsLineAndField) {
  const std::string dir = testing::temp_dir();
  const std::string head =
      "{\"format\": \"fibertwin-waveform/1\", \"rules\": \"moons-waveform\", \"model\": \"moons\", "
      "\"segment_s\": 0.125, \"alpha_steps_per_rev\": 43200, \"beta_steps_per_rev\": 32000, "
      "\"segments\": 2,\n\"positioners\": [\n";
  const auto bad = [&](const std::string& units, const std::string& what) {
    testing::write_text(dir + "/bad.json", head + units + "]}\n");
    FIBERTWIN_EXPECT_THROWS_MESSAGE(read_waveform(dir + "/bad.json"), InputError, what);
  };
  const std::string ok =
      "{\"id\": 1, \"alpha_start_deg\": 90, \"beta_start_deg\": 180, \"alpha\": [0, 0], "
      "\"beta\": [0, 0]},\n";
  bad(ok + "{\"id\": 2, \"alpha_start_deg\": 90, \"beta_start_deg\": 180, \"alpha\": [0, 1.5], "
           "\"beta\": [0, 0]}\n",
      "bad.json:4: field 'positioners[1].alpha[1]'");
  bad(ok + "{\"id\": 1, \"alpha_start_deg\": 90, \"beta_start_deg\": 180, \"alpha\": [0, 0], "
           "\"beta\": [0, 0]}\n",
      "bad.json:4: field 'positioners[1].id': duplicate id 1");
  bad("{\"id\": 3, \"alpha_start_deg\": 90, \"beta_start_deg\": 180, \"alpha\": [0], \"beta\": "
      "[0, 0]}\n",
      "bad.json:3: field 'positioners[0].alpha': 1 segments, the waveform has 2");
  testing::write_text(dir + "/bad.json", "{\"format\": 3}");
  FIBERTWIN_EXPECT_THROWS_MESSAGE(read_waveform(dir + "/bad.json"), InputError, "'format'");
}

// The point lists' simplification: first and last sample kept, every sample within the error of
// the lists' linear motion, a straight run one chord, and with no error every corner kept.
TEST(PointPaths, SimplifiedSamplesStayWithinTheError) {
  std::vector<double> t, q;
  uint64_t state = 12345;
  double angle = 0;
  for (int k = 0; k < 400; ++k) {
    t.push_back(0.05 * k);
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    angle += (k / 50 % 2 ? 0.01 : -0.004) * (1 + static_cast<double>(state >> 40) / (1 << 24));
    q.push_back(angle);
  }
  for (const double error : {0.0, 1e-4, 1e-3, 0.01, 0.1}) {
    SCOPED_TRACE(error);
    const std::vector<size_t> kept = simplified_samples(t, q, error);
    ASSERT_GE(kept.size(), 2u);
    EXPECT_EQ(kept.front(), 0u);
    EXPECT_EQ(kept.back(), t.size() - 1);
    for (size_t j = 1; j < kept.size(); ++j)
      for (size_t k = kept[j - 1]; k <= kept[j]; ++k) {
        const double u = (t[k] - t[kept[j - 1]]) / (t[kept[j]] - t[kept[j - 1]]);
        EXPECT_LE(std::abs(q[kept[j - 1]] + u * (q[kept[j]] - q[kept[j - 1]]) - q[k]),
                  error + 1e-15);
      }
    if (error >= 0.01) {
      EXPECT_LT(kept.size(), 40u);
    }
  }
  EXPECT_EQ(simplified_samples(t, std::vector<double>(t.size(), 1.5), 0).size(), 2u);
  const std::vector<double> zigzag = {0, 1, 0, 1, 0};
  EXPECT_EQ(simplified_samples({0, 1, 2, 3, 4}, zigzag, 0).size(), 5u);
  EXPECT_EQ(simplified_samples({0, 1, 2, 3, 4}, zigzag, 0.5).size(), 5u);
  EXPECT_EQ(simplified_samples({0, 1, 2, 3, 4}, zigzag, 1.0).size(), 2u);
}

// The sdssv model's rule set is a point list; a model file's "drive" of an unknown kind is named.
TEST(PointPaths, TheSdssvRuleSetIsAPointList) {
  const Model m = load_model("sdssv");
  ASSERT_TRUE(m.drive.has_value());
  EXPECT_EQ(m.drive->name, "sdssv-trajectory");
  EXPECT_EQ(m.drive->kind, DriveRules::Kind::kPoints);
  EXPECT_NEAR(m.drive->max_error / kRadPerDeg, 0.1, 1e-12);
  EXPECT_THROW(segment_rules(m, "plan --drive"), InputError);
  EXPECT_EQ(load_model("moons").drive->kind, DriveRules::Kind::kSegments);
}

}  // namespace
}  // namespace fibertwin
