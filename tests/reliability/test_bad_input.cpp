// Every bad-input class of issue 6 through the fibertwin command, as a user meets it: the
// `file:line: message` text and the documented exit code (README "Exit codes").
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "models/error.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::run_fibertwin;
using testing::write_text;

constexpr int kBadInput = static_cast<int>(ExitCode::kBadInput);
constexpr int kInvalidScene = static_cast<int>(ExitCode::kInvalidScene);
constexpr int kTooLarge = static_cast<int>(ExitCode::kTooLarge);

// Runs `args` and expects `code` and `message` in the output, and no trajectory written.
void expect_failure(const std::string& args, int code, const std::string& message,
                    const std::string& out_file) {
  std::string out;
  EXPECT_EQ(run_fibertwin(args, &out), code) << args << "\n" << out;
  EXPECT_NE(out.find(message), std::string::npos) << "expected \"" << message << "\" in:\n" << out;
  if (!out_file.empty()) {
    EXPECT_FALSE(std::filesystem::exists(out_file)) << out_file;
  }
}

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = testing::temp_dir();
    write_text(dir + "/l.csv", "id,x_mm,y_mm\n1,0,0\n2,25.2587,0\n");
    write_text(dir + "/t.csv", "id,x_mm,y_mm\n1,-5,10\n2,30,10\n");
  }
  // `plan` with this layout and these targets (files under dir).
  std::string plan(const std::string& layout, const std::string& targets) const {
    return "plan --layout " + dir + "/" + layout + " --targets " + dir + "/" + targets + " --out " +
           out();
  }
  std::string out() const { return dir + "/out.csv"; }
  std::string dir;
};

TEST_F(BadInput, GoodSceneIsTheBaseline) {
  std::string text;
  ASSERT_EQ(run_fibertwin(plan("l.csv", "t.csv") + " --quiet", &text), 0) << text;
}

TEST_F(BadInput, LayoutCsvClasses) {
  const std::string t = "t.csv";
  write_text(dir + "/a.csv", "id,x_mm\n1,0\n");
  expect_failure(plan("a.csv", t), kBadInput, dir + "/a.csv:1: missing column 'y_mm'", out());
  write_text(dir + "/a.csv", "id,x_mm,y_mm\n1,0,0,7\n");
  expect_failure(plan("a.csv", t), kBadInput,
                 dir + "/a.csv:2: expected 3 cells as in the header, got 4", out());
  write_text(dir + "/a.csv", "id,x_mm,y_mm\n1,0\n");
  expect_failure(plan("a.csv", t), kBadInput,
                 dir + "/a.csv:2: expected 3 cells as in the header, got 2", out());
  write_text(dir + "/a.csv", "id,x_mm,y_mm\n1,zero,0\n");
  expect_failure(plan("a.csv", t), kBadInput,
                 dir + "/a.csv:2: column 'x_mm': expected a finite number, got 'zero'", out());
  write_text(dir + "/a.csv", "id,x_mm,y_mm\n1,nan,0\n");
  expect_failure(plan("a.csv", t), kBadInput,
                 "a.csv:2: column 'x_mm': expected a finite number, got 'nan'", out());
  write_text(dir + "/a.csv", "id,x_mm,y_mm\n1,0,-inf\n");
  expect_failure(plan("a.csv", t), kBadInput,
                 "a.csv:2: column 'y_mm': expected a finite number, got '-inf'", out());
  write_text(dir + "/a.csv", "id,x_mm,y_mm\n1,0,1e999\n");
  expect_failure(plan("a.csv", t), kBadInput,
                 "a.csv:2: column 'y_mm': expected a finite number, got '1e999'", out());
  write_text(dir + "/a.csv", "id,x_mm,y_mm\n1,0,0\n1,30,0\n");
  expect_failure(plan("a.csv", t), kBadInput, "a.csv:3: duplicate id 1 (first on line 2)", out());
  write_text(dir + "/a.csv", "");
  expect_failure(plan("a.csv", t), kBadInput, "a.csv: empty file: no header line", out());
  write_text(dir + "/a.csv", "id,x_mm,y_mm\n");
  expect_failure(plan("a.csv", t), kBadInput, "a.csv: the layout has no positioners", out());
  write_text(dir + "/a.csv", std::string("id,x_mm,y_mm\n1,0\0\x7f\x45LF,0\n", 24));
  expect_failure(plan("a.csv", t), kBadInput, "a.csv:2: binary data (a NUL byte)", out());
  expect_failure(plan("nosuch.csv", t), kBadInput, "nosuch.csv: cannot open the file", out());
  expect_failure(plan("", t), kBadInput, "not a regular file", out());  // the directory itself
}

TEST_F(BadInput, HugeFilesAndLinesAreRefusedBeforeReading) {
  // A sparse file: 600 MiB by its size, no disk used; refused by its size alone.
  const std::string huge = dir + "/huge.csv";
  { std::ofstream(huge) << "id,x_mm,y_mm\n"; }
  ASSERT_EQ(::truncate(huge.c_str(), off_t{600} << 20), 0);
  expect_failure(plan("huge.csv", "t.csv"), kTooLarge,
                 "huge.csv: file too large: 600 MiB, the limit is 512 MiB", out());
  expect_failure(plan("l.csv", "huge.csv"), kTooLarge, "file too large", out());
  write_text(dir + "/long.csv", "id,x_mm,y_mm\n1,0," + std::string(70000, '0') + "\n");
  expect_failure(plan("long.csv", "t.csv"), kTooLarge,
                 "long.csv:2: line too long: 70004 bytes, the limit is 65536", out());
}

TEST_F(BadInput, LayoutInMetresGetsAHint) {
  write_text(dir + "/m.csv", "id,x_mm,y_mm\n1,0,0\n2,0.0252587,0\n3,0.0126,0.0218\n");
  expect_failure(plan("m.csv", "t.csv"), kInvalidScene,
                 "is the layout in metres? (multiply x_mm and y_mm by 1000)", out());
}

TEST_F(BadInput, TargetCsvClasses) {
  const std::string l = "l.csv";
  write_text(dir + "/b.csv", "id,y_mm\n1,0\n");
  expect_failure(plan(l, "b.csv"), kBadInput, "b.csv:1: missing column 'x_mm'", out());
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n1,0,10,3\n");
  expect_failure(plan(l, "b.csv"), kBadInput, "b.csv:2: expected 3 cells as in the header, got 4",
                 out());
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n1,0,ten\n");
  expect_failure(plan(l, "b.csv"), kBadInput,
                 "b.csv:2: column 'y_mm': expected a finite number, got 'ten'", out());
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n1,NaN,10\n");
  expect_failure(plan(l, "b.csv"), kBadInput,
                 "b.csv:2: column 'x_mm': expected a finite number, got 'NaN'", out());
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n1,inf,10\n");
  expect_failure(plan(l, "b.csv"), kBadInput, "got 'inf'", out());
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n1,0,10\n1,0,12\n");
  expect_failure(plan(l, "b.csv"), kBadInput, "b.csv:3: a second target for id 1 (first on line 2)",
                 out());
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n7,0,10\n");
  expect_failure(plan(l, "b.csv"), kBadInput, "b.csv:2: unknown id 7: not in the layout", out());
  write_text(dir + "/b.csv", "");
  expect_failure(plan(l, "b.csv"), kBadInput, "b.csv: empty file", out());
  write_text(dir + "/b.csv", std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16));
  expect_failure(plan(l, "b.csv"), kBadInput, "binary data", out());
  write_text(dir + "/b.csv", "id,x_mm,y_mm,parity\n1,0,10,X\n");
  expect_failure(plan(l, "b.csv"), kBadInput,
                 "b.csv:2: column 'parity': expected L, R or empty, got 'X'", out());
}

TEST_F(BadInput, InvalidScenesAreListed) {
  const std::string l = "l.csv";
  // Outside the annulus, with the miss distance.
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n1,0,30\n");
  expect_failure(plan(l, "b.csv"), kInvalidScene,
                 "b.csv:2: target of positioner 1 is 30.000 mm from its base, outside the patrol "
                 "annulus [9.000, 25.000] mm (misses by 5.000 mm)",
                 out());
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n1,0,3\n");
  expect_failure(plan(l, "b.csv"), kInvalidScene, "(misses by 6.000 mm)", out());
  // Closer than the minimum fiber separation (MOONS: 4 mm), both ids and the distance.
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n1,12.6,0\n2,15.6,0\n");
  expect_failure(plan(l, "b.csv"), kInvalidScene,
                 "b.csv:2: 1 pair(s) of targets closer than the minimum fiber separation 4.000 mm: "
                 "ids 1 and 2 at 3.000 mm (lines 2, 3);",
                 out());
  // Start poses that collide, and out of the joint ranges.
  write_text(dir + "/s.csv", "id,x_mm,y_mm,alpha_deg,beta_deg\n1,0,0,0,360\n2,25.2587,0,180,360\n");
  write_text(dir + "/b.csv", "id,x_mm,y_mm\n");
  expect_failure(plan("s.csv", "b.csv"), kInvalidScene,
                 "s.csv:2: positioners 1 and 2 already collide in their start poses", out());
  write_text(dir + "/s.csv", "id,x_mm,y_mm,alpha_deg,beta_deg\n1,0,0,0,400\n");
  expect_failure(
      plan("s.csv", "b.csv"), kInvalidScene,
      "s.csv:2: positioner 1: start pose (0.000, 400.000) deg is outside the joint ranges", out());
}

TEST_F(BadInput, SkipInvalidPlansTheRestAndListsWhatItSkipped) {
  // 1: start collides with 2 (both disabled); 4: outside its annulus; 5 and 6: too close (6 is
  // dropped, the later line); 7: start pose out of range (disabled); 8: its parity R needs beta
  // beyond the stop; 3: plannable.
  write_text(dir + "/s.csv",
             "id,x_mm,y_mm,alpha_deg,beta_deg\n"
             "1,0,0,0,360\n2,25.2587,0,180,360\n3,0,60,,\n4,60,0,,\n5,-60,0,,\n6,-85.26,0,,\n7,0,-"
             "60,0,400\n8,0,120,,\n");
  write_text(dir + "/b.csv",
             "id,x_mm,y_mm,parity\n1,0,10,\n3,10,60,\n4,60,40,\n5,-72,0,\n6,-74,0,\n7,0,-45,\n"
             "8,24.8,120,R\n");
  std::string text;
  ASSERT_EQ(
      run_fibertwin(plan("s.csv", "b.csv") + " --skip-invalid --report " + dir + "/r.json", &text),
      0)
      << text;
  EXPECT_NE(text.find("skipped: 7, listed in the report"), std::string::npos) << text;
  const auto report = nlohmann::json::parse(testing::read_text(dir + "/r.json"));
  std::map<int, std::string> reasons;
  for (const auto& k : report["skipped"])
    reasons[k["id"].get<int>()] += k["reason"].get<std::string>() + ";";
  EXPECT_NE(reasons[1].find("start pose collides with positioner 2"), std::string::npos)
      << reasons[1];
  EXPECT_NE(reasons[2].find("start pose collides with positioner 1"), std::string::npos)
      << reasons[2];
  EXPECT_NE(reasons[4].find("outside the patrol annulus (misses by"), std::string::npos)
      << reasons[4];
  EXPECT_NE(reasons[6].find("closer than the minimum fiber separation to the target of 5"),
            std::string::npos)
      << reasons[6];
  EXPECT_NE(reasons[7].find("start pose outside the joint ranges"), std::string::npos)
      << reasons[7];
  EXPECT_NE(
      reasons[8].find("unreachable within the joint ranges (and keep-out) in every allowed parity"),
      std::string::npos)
      << reasons[8];
  EXPECT_EQ(reasons.count(3), 0u);
  EXPECT_EQ(reasons.count(5), 0u);
  const auto& converged = report["converged_ids"];
  EXPECT_NE(std::find(converged.begin(), converged.end(), 3), converged.end()) << report.dump();
}

TEST_F(BadInput, TrajectoryCsvClasses) {
  const std::string scene =
      "check --layout " + dir + "/l.csv --targets " + dir + "/t.csv --traj " + dir + "/x.csv";
  const std::string header = "id,t_s,alpha_deg,beta_deg\n";
  write_text(dir + "/x.csv", "id,t_s,alpha_deg\n1,0,0\n");
  expect_failure(scene, kBadInput, "x.csv:1: missing column 'beta_deg'", "");
  write_text(dir + "/x.csv", header + "1,0,0,180,5\n");
  expect_failure(scene, kBadInput, "x.csv:2: expected 4 cells as in the header, got 5", "");
  write_text(dir + "/x.csv", header + "1,0,zero,180\n");
  expect_failure(scene, kBadInput,
                 "x.csv:2: column 'alpha_deg': expected a finite number, got 'zero'", "");
  write_text(dir + "/x.csv", header + "1,0,0,nan\n2,0,0,180\n");
  expect_failure(scene, kBadInput,
                 "x.csv:2: column 'beta_deg': expected a finite number, got 'nan'", "");
  write_text(dir + "/x.csv", header + "1,0,inf,180\n");
  expect_failure(scene, kBadInput, "got 'inf'", "");
  write_text(dir + "/x.csv", header + "1,0,0,180\n1,0,0,180\n2,0,0,180\n");
  expect_failure(scene, kBadInput, "x.csv:3: column 't_s': times must increase for each id", "");
  write_text(dir + "/x.csv", header + "1,0,0,180\n9,0,0,180\n");
  expect_failure(scene, kBadInput, "x.csv:3: unknown id 9", "");
  write_text(dir + "/x.csv", header + "1,0,0,180\n");
  expect_failure(scene, kBadInput, "positioner 2 of the layout has no rows", "");
  write_text(dir + "/x.csv", "");
  expect_failure(scene, kBadInput, "x.csv: empty file", "");
  write_text(dir + "/x.csv", header + std::string("1,0,\0\0,180\n", 11));
  expect_failure(scene, kBadInput, "x.csv:2: binary data", "");
}

TEST_F(BadInput, ModelJsonClasses) {
  const std::string args =
      "plan --hex 7 --random-targets 1 --out " + out() + " --model " + dir + "/m.json";
  write_text(dir + "/m.json", "");
  expect_failure(args, kBadInput, "m.json: not valid JSON", out());
  write_text(dir + "/m.json", "{\"name\": \"x\",");
  expect_failure(args, kBadInput, "m.json: not valid JSON", out());
  write_text(dir + "/m.json", std::string("{\0\0}", 4));
  expect_failure(args, kBadInput, "m.json:1: binary data", out());
  write_text(dir + "/m.json", "{\"alpha_length_mm\": NaN}");
  expect_failure(args, kBadInput, "not valid JSON", out());
  write_text(dir + "/m.json", "[1, 2]");
  expect_failure(args, kBadInput, "m.json: ", out());
  // The built-in MOONS model with one number made infinite, one key misspelt, one key missing.
  nlohmann::json moons;
  {
    std::ifstream in(std::string(FIBERTWIN_SOURCE_DIR) + "/models/builtin/moons.json");
    ASSERT_TRUE(in) << "models/builtin/moons.json";
    in >> moons;
  }
  nlohmann::json m = moons;
  m["alpha_length_mm"]["value"] = 1e308;
  std::string dumped = m.dump();
  dumped.replace(dumped.find("1e+308"), 6, "1e999");
  write_text(dir + "/m.json", dumped);
  expect_failure(args, kBadInput, "number overflow parsing '1e999'", out());
  m = moons;
  m["alpha_lenght_mm"] = m["alpha_length_mm"];
  write_text(dir + "/m.json", m.dump());
  expect_failure(args, kBadInput, "alpha_lenght_mm", out());
  m = moons;
  m.erase("beta_length_mm");
  write_text(dir + "/m.json", m.dump());
  expect_failure(args, kBadInput, "beta_length_mm", out());
}

TEST_F(BadInput, MoonsFilesClasses) {
  const std::string paf = dir + "/c.cfg";
  const std::string args = "plan --layout " + paf + " --random-targets 1 --out " + out();
  write_text(paf, "");
  expect_failure(args, kBadInput, "c.cfg: no INS.POSn.RFOCAL entries", out());
  write_text(paf, std::string("PAF.HDR.START\0\0\0", 16));
  expect_failure(args, kBadInput, "c.cfg:1: binary data", out());
  write_text(paf, "INS.POS1.RFOCAL  \"abc\";\n");
  expect_failure(args, kBadInput, "c.cfg:", out());
  write_text(paf, "INS.POS1.RFOCAL  nan;\n");
  expect_failure(args, kBadInput, "c.cfg:", out());
  // A MOONS target list (id form) against a CSV layout.
  const std::string list = dir + "/targets.txt";
  const std::string targs = "plan --layout " + dir + "/l.csv --targets " + list + " --out " + out();
  write_text(list, "");
  expect_failure(targs, kBadInput, "targets.txt: no target lines", out());
  write_text(list, "1 zz 0 R 1\n");
  expect_failure(targs, kBadInput, "targets.txt:1:", out());
  write_text(list, "1 inf 0 R 1\n");
  expect_failure(targs, kBadInput, "targets.txt:1:", out());
  write_text(list, "1 15 0 Q 1\n");
  expect_failure(targs, kBadInput, "targets.txt:1: parity: expected R or L, got 'Q'", out());
  write_text(list, "9 15 0 R 1\n");
  expect_failure(targs, kBadInput, "targets.txt:1: unknown positioner id '9'", out());
  write_text(list, std::string("1 15\0 0 R 1\n", 12));
  expect_failure(targs, kBadInput, "targets.txt:1: binary data", out());
}

TEST_F(BadInput, TwinFaultsAndCheckpointClasses) {
  constexpr int kUsage = static_cast<int>(ExitCode::kUsage);
  const std::string twin =
      "twin --layout " + dir + "/l.csv --targets " + dir + "/t.csv --out " + out() + " ";
  expect_failure(twin + "--drop 1:1.5", kUsage, "--drop 1:1.5: the probability must be in [0, 1]",
                 out());
  expect_failure(twin + "--delay 1", kUsage, "--delay 1: expected ID:SECONDS", out());
  expect_failure(twin + "--stuck 1:gamma:1", kUsage, "joint 'gamma': expected alpha or beta",
                 out());
  expect_failure(twin + "--drop 9:0.5", kBadInput, "fault on positioner 9: no such id", out());
  write_text(dir + "/f.json", R"({"faults": [{"kind": "delayed", "id": 1, "delay": 0.1}]})");
  expect_failure(twin + "--faults " + dir + "/f.json", kBadInput,
                 "f.json: faults[0]: unknown key 'delay' for a delayed fault", out());
  write_text(dir + "/g.json", "{\"faults\": [");
  expect_failure(twin + "--faults " + dir + "/g.json", kBadInput, "g.json: not valid JSON", out());
  expect_failure(twin + "--resume", kUsage, "resuming needs a checkpoint file", out());
  expect_failure(twin + "--checkpoint " + dir + "/c.json --resume", kBadInput,
                 "c.json: cannot open the checkpoint (nothing to resume)", out());
  write_text(dir + "/c.json", "{\"format\": \"fibertwin-field/1\"}");
  expect_failure(twin + "--checkpoint " + dir + "/c.json --resume", kBadInput,
                 "c.json: not a checkpoint", out());
}

TEST_F(BadInput, RecordedFieldClasses) {
  write_text(dir + "/x.json", R"({"format": "fibertwin-field/1", "model": "moons",
                                  "layout": {"hex": 7}})");
  expect_failure("regress " + dir + "/x.json", kBadInput, "x.json: missing \"targets\"", "");
  write_text(dir + "/y.json", R"({"format": "fibertwin-field/1", "model": "moons",
                                  "layout": {"hex": 7}, "targets": {"random_seed": 1},
                                  "colour": 3})");
  expect_failure("regress " + dir + "/y.json", kBadInput, "y.json: field: unknown key 'colour'",
                 "");
}

}  // namespace
}  // namespace fibertwin
