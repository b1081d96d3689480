// The way back (issue 12 item 5): plan --to-datum and --round-trip, checked with check --to-datum.
#include <filesystem>

#include <gtest/gtest.h>

#include "models/model.h"
#include "scenes/generate.h"
#include "scenes/trajectory.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::run_fibertwin;

const char* kField = " --hex 37 --random-targets 2";

TEST(WayBack, RoundTripWritesTheMoveAndItsWayBackWhichEndsAtTheDatum) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(
      run_fibertwin(std::string("plan") + kField + " --round-trip --out " + dir + "/m.csv", &out),
      0)
      << out;
  EXPECT_NE(out.find("way back to the datum"), std::string::npos) << out;
  // The move checks as a move to the targets, the way back as a way back, not the other way.
  EXPECT_EQ(run_fibertwin(std::string("check") + kField + " --traj " + dir + "/m.csv", &out), 0)
      << out;
  ASSERT_EQ(run_fibertwin(std::string("check") + kField + " --to-datum --traj " + dir +
                              "/m.back.csv --report " + dir + "/c.json",
                          &out),
            0)
      << out;
  EXPECT_NE(out.find("at the datum 37 / 37 positioners"), std::string::npos) << out;
  EXPECT_NE(out.find("collisions: 0"), std::string::npos) << out;
  EXPECT_NE(testing::read_text(dir + "/c.json").find("\"at_datum\": 37"), std::string::npos);
  EXPECT_EQ(run_fibertwin(std::string("check") + kField + " --traj " + dir + "/m.back.csv", &out),
            1)
      << out;
  EXPECT_NE(out.find("start pose"), std::string::npos) << out;
  EXPECT_EQ(
      run_fibertwin(std::string("check") + kField + " --to-datum --traj " + dir + "/m.csv", &out),
      1)
      << out;
  EXPECT_NE(out.find("datum"), std::string::npos) << out;
  // The twin follows it (it replays from the trajectory's first sample) without a contact.
  EXPECT_EQ(
      run_fibertwin(std::string("validate") + kField + " --traj " + dir + "/m.back.csv", &out), 0)
      << out;

  // The way back starts where the move ends and ends where it started, sample for sample.
  const Layout layout = hex_layout(37, load_model("moons").pitch_mm);
  const Trajectory move = read_trajectory(dir + "/m.csv", layout);
  const Trajectory back = read_trajectory(dir + "/m.back.csv", layout);
  ASSERT_EQ(back.samples(), move.samples());
  EXPECT_NEAR(back.times.back(), move.times.back(), 1e-9);
  const size_t m = move.samples();
  for (size_t k = 0; k < m; k += m / 7)
    for (size_t i = 0; i < 37; ++i) EXPECT_EQ(back.pose(k, i), move.pose(m - 1 - k, i));
}

TEST(WayBack, ToDatumWritesTheWayBackAlone) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin(std::string("plan") + kField + " --round-trip --quiet --out " + dir +
                              "/m.csv --back " + dir + "/b.csv",
                          &out),
            0)
      << out;
  ASSERT_EQ(run_fibertwin(
                std::string("plan") + kField + " --to-datum --quiet --out " + dir + "/d.csv", &out),
            0)
      << out;
  EXPECT_EQ(testing::read_text(dir + "/d.csv"), testing::read_text(dir + "/b.csv"));
}

TEST(WayBack, OptionsThatContradictAreUsageErrors) {
  const std::string dir = testing::temp_dir();
  std::string out;
  EXPECT_EQ(run_fibertwin(std::string("plan") + kField + " --back " + dir + "/b.csv", &out), 2)
      << out;
  EXPECT_EQ(run_fibertwin(std::string("plan") + kField + " --to-datum --round-trip", &out), 2)
      << out;
  EXPECT_EQ(run_fibertwin(std::string("plan") + kField + " --round-trip --out " + dir +
                              "/m.csv --back " + dir + "/m.csv",
                          &out),
            2)
      << out;
  EXPECT_NE(out.find("would overwrite the move"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/m.csv"));
  // A way back that cannot be written: refused before planning, and the move not written either.
  EXPECT_EQ(run_fibertwin(std::string("plan") + kField + " --round-trip --out " + dir +
                              "/m.csv --back " + dir + "/no/such/dir/b.csv",
                          &out),
            3)
      << out;
  EXPECT_NE(out.find("no/such/dir/b.csv: cannot write"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/m.csv"));
}

}  // namespace
}  // namespace fibertwin
