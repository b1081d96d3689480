// fibertwin decollide as a user runs it after a power cut: separate, check, then plan from there.
#include <filesystem>

#include <gtest/gtest.h>

#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::run_fibertwin;

// Units 1 and 2 extended towards each other along the x axis: their arms overlap.
std::string tangled(bool first_enabled, bool second_enabled) {
  std::string s = "id,x_mm,y_mm,alpha_deg,beta_deg,enabled\n";
  s.append("1,0,0,5,360,").append(first_enabled ? "1" : "0").append("\n");
  s.append("2,25.2587,0,180,360,").append(second_enabled ? "1" : "0").append("\n");
  s.append("3,12.62935,21.8747,270,180,1\n");
  return s;
}

TEST(DecollideCommand, SeparatesThenThePlanStartsFromTheLayoutItWrites) {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/l.csv", tangled(true, true));
  testing::write_text(dir + "/t.csv", "id,x_mm,y_mm\n1,0,15\n3,12.62935,33.8747\n");
  const std::string scene = " --layout " + dir + "/l.csv --targets " + dir + "/t.csv";
  std::string out;
  // The plan refuses the tangled start and says what to do.
  EXPECT_EQ(run_fibertwin("plan" + scene + " --out " + dir + "/p.csv", &out), 4) << out;
  EXPECT_NE(out.find("fibertwin decollide separates them"), std::string::npos) << out;
  ASSERT_EQ(run_fibertwin("decollide" + scene + " --out " + dir + "/d.csv --layout-out " + dir +
                              "/s.csv --report " + dir + "/d.json",
                          &out),
            0)
      << out;
  EXPECT_NE(out.find("separated"), std::string::npos) << out;
  const std::string report = testing::read_text(dir + "/d.json");
  EXPECT_NE(report.find("\"separated\": true"), std::string::npos) << report;
  EXPECT_NE(report.find("\"ids\": [\n        1,\n        2\n      ]"), std::string::npos) << report;
  // Checked as a separating move it is clean; as an ordinary one its start collides.
  EXPECT_EQ(run_fibertwin("check" + scene + " --separating --traj " + dir + "/d.csv", &out), 0)
      << out;
  EXPECT_EQ(run_fibertwin("check" + scene + " --traj " + dir + "/d.csv", &out), 1) << out;
  // From the poses it leaves, the move plans and checks.
  const std::string after = " --layout " + dir + "/s.csv --targets " + dir + "/t.csv";
  ASSERT_EQ(run_fibertwin("plan" + after + " --quiet --out " + dir + "/p.csv", &out), 0) << out;
  EXPECT_EQ(run_fibertwin("check" + after + " --quiet --traj " + dir + "/p.csv", &out), 0) << out;
}

TEST(DecollideCommand, WhatCannotBeSeparatedIsReportedWithExitOne) {
  const std::string dir = testing::temp_dir();
  // Unit 2 disabled: unit 1 must get clear alone, which it can; then disable both.
  testing::write_text(dir + "/l.csv", tangled(true, false));
  testing::write_text(dir + "/t.csv", "id,x_mm,y_mm\n");
  std::string out;
  EXPECT_EQ(run_fibertwin("decollide --layout " + dir + "/l.csv --targets " + dir +
                              "/t.csv --out " + dir + "/d.csv",
                          &out),
            0)
      << out;
  EXPECT_NE(out.find("positioner 1:"), std::string::npos) << out;
  testing::write_text(dir + "/l2.csv", tangled(false, false));
  EXPECT_EQ(run_fibertwin("decollide --layout " + dir + "/l2.csv --targets " + dir +
                              "/t.csv --out " + dir + "/d2.csv --report " + dir + "/d2.json",
                          &out),
            1)
      << out;
  EXPECT_NE(out.find("NOT SEPARATED"), std::string::npos) << out;
  EXPECT_NE(out.find("positioners 1 and 2"), std::string::npos) << out;
  EXPECT_NE(testing::read_text(dir + "/d2.json").find("\"separated\": false"), std::string::npos);
  // Outputs that would overwrite each other, or cannot be written: refused, nothing written.
  EXPECT_EQ(run_fibertwin("decollide --layout " + dir + "/l.csv --targets " + dir +
                              "/t.csv --out " + dir + "/x.csv --layout-out " + dir + "/x.csv",
                          &out),
            2)
      << out;
  EXPECT_EQ(run_fibertwin("decollide --layout " + dir + "/l.csv --targets " + dir +
                              "/t.csv --out " + dir + "/x.csv --report " + dir + "/none/r.json",
                          &out),
            3)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.csv"));
}

}  // namespace
}  // namespace fibertwin
