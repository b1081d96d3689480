// The fibertwin command as a user runs it: exit codes, messages, outputs.
#include <algorithm>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/scene.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::run_fibertwin;

TEST(Cli, PlanThenCheckOnAGeneratedField) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("plan --hex 61 --random-targets 3 --out " + dir + "/t.csv --report " +
                              dir + "/r.json",
                          &out),
            0)
      << out;
  EXPECT_NE(out.find("converged"), std::string::npos);
  const std::string report = testing::read_text(dir + "/r.json");
  for (const char* key :
       {"\"positioners\"", "\"targets\"", "\"converged\"", "\"converged_ids\"", "\"makespan_s\"",
        "\"lower_bound_s\"", "\"min_clearance_mm\"", "\"steps\"", "\"plan_seconds\"", "\"threads\"",
        "\"model\"", "\"parameters\""})
    EXPECT_NE(report.find(key), std::string::npos) << key;
  EXPECT_EQ(report.find("nan"), std::string::npos);
  ASSERT_EQ(run_fibertwin("check --hex 61 --random-targets 3 --traj " + dir + "/t.csv", &out), 0)
      << out;
  EXPECT_NE(out.find("collisions: 0"), std::string::npos) << out;
}

TEST(Cli, ValidateFailsATrajectoryTheTwinCannotFollow) {
  // Issue 13: beta driven 30 degrees past its hard stop, clear of the neighbour.
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/l.csv", "id,x_mm,y_mm\n1,0,0\n2,25.2587,0\n");
  testing::write_text(dir + "/t.csv", "id,x_mm,y_mm\n");
  std::string traj = "id,t_s,alpha_deg,beta_deg\n";
  for (int id : {1, 2})
    for (int k = 0; k <= 180; ++k) {
      const double beta = id == 1 ? std::max(0.0, 180.0 - k) : 180.0;
      traj += std::to_string(id) + "," + std::to_string(k * 0.05) + ",90," + std::to_string(beta) +
              "\n";
    }
  testing::write_text(dir + "/m.csv", traj);
  std::string out;
  EXPECT_EQ(run_fibertwin("validate --layout " + dir + "/l.csv --targets " + dir +
                              "/t.csv --traj " + dir + "/m.csv --report " + dir + "/v.json",
                          &out),
            1)
      << out;
  EXPECT_NE(out.find("NOT FOLLOWED"), std::string::npos) << out;
  EXPECT_NE(out.find("positioner 1 beta range"), std::string::npos) << out;
  EXPECT_NE(testing::read_text(dir + "/v.json").find("\"not followed\""), std::string::npos);
}

TEST(Cli, CampaignPlansAndChecksEveryField) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("campaign --hex 37 --seeds 1 4 --parities alternate --threads 2 --out " +
                              dir + "/c.csv",
                          &out),
            0)
      << out;
  EXPECT_NE(out.find("campaign: 4 fields"), std::string::npos) << out;
  EXPECT_NE(out.find(" 0 collisions or violations"), std::string::npos) << out;
  const std::string csv = testing::read_text(dir + "/c.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5) << csv;  // header and four fields
  EXPECT_NE(csv.find("seed 2 open,"), std::string::npos) << csv;
  // The same rows whatever the threads (plan times aside).
  ASSERT_EQ(run_fibertwin("campaign --hex 37 --seeds 1 4 --parities alternate --threads 1 --out " +
                              dir + "/c1.csv",
                          &out),
            0);
  auto without_time = [](std::string text) {
    std::string kept;
    size_t at = 0;
    while (at < text.size()) {
      const size_t end = text.find('\n', at);
      std::string line = text.substr(at, end - at);
      const size_t last = line.rfind(',', line.size() - 1);
      const size_t time = line.rfind(',', last - 1);
      kept += line.substr(0, time) + "\n";
      at = end + 1;
    }
    return kept;
  };
  EXPECT_EQ(without_time(csv), without_time(testing::read_text(dir + "/c1.csv")));
  EXPECT_EQ(run_fibertwin("campaign --hex 37 --seeds 1 2 --parities sometimes", &out), 2) << out;
}

TEST(Cli, PlansTheRealMoons2016Field) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  const std::string data = testing::shared_data("moons/from_Stefano/1006Pos/");
  const std::string scene =
      "--layout " + data + "mpmcfgINSfps_2016_07_25.cfg --targets " + data + "output_4.txt";
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("plan " + scene + " --threads 2 --quiet --out " + dir + "/t.csv", &out),
            0)
      << out;
  EXPECT_EQ(out, "");
  ASSERT_EQ(run_fibertwin("check " + scene + " --threads 2 --traj " + dir + "/t.csv", &out), 0)
      << out;
  EXPECT_NE(out.find("OK: no collision, no violation"), std::string::npos) << out;
}

// LCO plug plate 12377: robot 926 has no fiber and sits, folded, where robot 982's target pose
// reaches. It is parked from the start, so 982 reaches its target (it was the plate's one
// feasible target left short) and every feasible target of the plate is reached.
TEST(Cli, AnSdssvRobotWithoutAFiberInItsNeighboursWayIsParked) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  const std::string scene =
      "--model sdssv --layout " +
      testing::shared_data(
          "sdssv/fps_calibrations/lco/wok_calibs/duPontFlatCMM/positionerTable.csv") +
      " --targets " + testing::shared_data("sdssv/coordio/tests/plPlugMapP-12377.par");
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(
      run_fibertwin("plan " + scene + " --out " + dir + "/t.csv --report " + dir + "/r.json", &out),
      0)
      << out;
  EXPECT_NE(out.find("parked: 27 without a target moved out of a neighbour's target pose"),
            std::string::npos)
      << out;
  const auto r = nlohmann::json::parse(testing::read_text(dir + "/r.json"));
  EXPECT_EQ(r["converged"], r["feasible_targets"]);
  bool parked = false;
  for (const auto& p : r["parked"]) parked = parked || p["id"] == 926;
  EXPECT_TRUE(parked) << r["parked"].dump();
  const auto& ids = r["converged_ids"];
  EXPECT_NE(std::find(ids.begin(), ids.end(), 982), ids.end());
  ASSERT_EQ(run_fibertwin("check " + scene + " --traj " + dir + "/t.csv", &out), 0) << out;
  EXPECT_NE(out.find("OK: no collision, no violation"), std::string::npos) << out;
}

TEST(Cli, PlansChecksAndRendersThePfsFocalPlane) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  const std::string pfs = testing::shared_data("pfs/");
  const std::string scene =
      "--model pfs --layout " + pfs + "pfs_utils/data/fiberids/grandfibermap.txt+" + pfs +
      "pfs_instdata/data/pfi/fiducials/fiducial_positions_20240513.csv+" + pfs +
      "pfs_instdata/data/pfi/fiducials/cobraInterference_20260731.csv --random-targets 2 "
      "--fill 0.8 --black-dots " +
      pfs + "pfs_instdata/data/pfi/dot/black_dots_mm-2024-11-05.csv";
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(
      run_fibertwin("plan " + scene + " --out " + dir + "/t.csv --report " + dir + "/r.json", &out),
      0)
      << out;
  // 2394 cobras and 96 fiducials; every cobra has a target, its own or its black dot, but one
  // whose dot is inside its keep-out (it holds, and the report lists it).
  EXPECT_NE(out.find("2490 positioners, 2393 targets"), std::string::npos) << out;
  EXPECT_NE(out.find("skipped: 1, listed in the report"), std::string::npos) << out;
  ASSERT_EQ(run_fibertwin("check " + scene + " --traj " + dir + "/t.csv", &out), 0) << out;
  EXPECT_NE(out.find("OK: no collision, no violation"), std::string::npos) << out;
  ASSERT_EQ(run_fibertwin("render " + scene + " --traj " + dir + "/t.csv --still " + dir +
                              "/s.png --size 320x240",
                          &out),
            0)
      << out;
  EXPECT_GT(std::filesystem::file_size(dir + "/s.png"), 1000u);
}

TEST(Cli, ThreadsZeroTakesTheFreeCoresAndPlansTheSameMove) {
  const std::string dir = testing::temp_dir();
  const std::string scene = "plan --hex 37 --random-targets 2 --quiet";
  std::string out;
  ASSERT_EQ(run_fibertwin(scene + " --threads 1 --out " + dir + "/one.csv", &out), 0) << out;
  ASSERT_EQ(
      run_fibertwin(scene + " --threads 0 --out " + dir + "/free.csv --report " + dir + "/r.json",
                    &out),
      0)
      << out;
  EXPECT_EQ(testing::read_text(dir + "/one.csv"), testing::read_text(dir + "/free.csv"));
  const std::string report = testing::read_text(dir + "/r.json");
  EXPECT_EQ(report.find("\"threads\": 0"), std::string::npos) << "0 is resolved to a count";
  EXPECT_NE(report.find("\"threads\": "), std::string::npos);
}

TEST(Cli, TwinTakesThePlannersFlagsFromTheOneTable) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(
      run_fibertwin("twin --hex 7 --random-targets 1 --dt 0.1 --max-escapes 2 --quiet --out " +
                        dir + "/t.csv",
                    &out),
      0)
      << out;
  // Samples every --dt.
  const std::string csv = testing::read_text(dir + "/t.csv");
  EXPECT_NE(csv.find("\n1,0.100000,"), std::string::npos) << csv.substr(0, 200);
  EXPECT_EQ(csv.find("\n1,0.050000,"), std::string::npos);
  // The table's ranges hold for the twin as for plan; the strategy is plan's only.
  EXPECT_EQ(run_fibertwin("twin --hex 7 --random-targets 1 --dt 0", &out), 2) << out;
  EXPECT_EQ(run_fibertwin("twin --hex 7 --random-targets 1 --strategy forward", &out), 2) << out;
  EXPECT_EQ(run_fibertwin("plan --hex 7 --random-targets 1 --dt 0", &out), 2) << out;
}

TEST(Cli, CheckFindsACollisionInAHandMadeTrajectory) {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/l.csv", "id,x_mm,y_mm\n1,0,0\n2,40,0\n");
  testing::write_text(dir + "/t.csv", "id,x_mm,y_mm\n");
  // Two arms swing into each other head on: positioner 1 sweeps through positioner 2's holder.
  testing::write_text(dir + "/traj.csv",
                      "id,t_s,alpha_deg,beta_deg\n"
                      "1,0,-50,360\n1,1,-40,360\n1,2,0,360\n1,3,40,360\n"
                      "2,0,180,360\n2,1,180,360\n2,2,180,360\n2,3,180,360\n");
  std::string out;
  EXPECT_EQ(run_fibertwin("check --layout " + dir + "/l.csv --targets " + dir + "/t.csv --traj " +
                              dir + "/traj.csv --report " + dir + "/c.json",
                          &out),
            1)
      << out;
  EXPECT_NE(out.find("positioners 1 and 2, layer upper"), std::string::npos) << out;
  EXPECT_NE(out.find("start pose"), std::string::npos) << out;   // not the layout's datum
  EXPECT_NE(out.find("alpha speed"), std::string::npos) << out;  // 40 deg in 1 s > 16.68 deg/s
  EXPECT_NE(testing::read_text(dir + "/c.json").find("\"collisions\""), std::string::npos);
}

TEST(Cli, BadInputGivesFileLineAndExitCodeAndNoOutput) {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/l.csv", "id,x_mm,y_mm\n1,0,0\n2,oops,0\n");
  testing::write_text(dir + "/t.csv", "id,x_mm,y_mm\n1,20,0\n");
  std::string out;
  EXPECT_EQ(run_fibertwin("plan --layout " + dir + "/l.csv --targets " + dir + "/t.csv --out " +
                              dir + "/o.csv",
                          &out),
            3);
  EXPECT_NE(out.find(dir + "/l.csv:3: column 'x_mm': expected a finite number, got 'oops'"),
            std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/o.csv"));
  // A target outside its annulus: an invalid scene.
  testing::write_text(dir + "/l.csv", "id,x_mm,y_mm\n1,0,0\n");
  testing::write_text(dir + "/t.csv", "id,x_mm,y_mm\n1,40,0\n");
  EXPECT_EQ(run_fibertwin("plan --layout " + dir + "/l.csv --targets " + dir + "/t.csv --out " +
                              dir + "/o.csv",
                          &out),
            4);
  EXPECT_NE(out.find("misses by 15.000 mm"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/o.csv"));
  // Unknown model, usage errors.
  EXPECT_EQ(
      run_fibertwin("plan --model nosuch --hex 7 --random-targets 1 --out " + dir + "/o.csv", &out),
      3);
  EXPECT_NE(out.find("built-in models are"), std::string::npos) << out;
  EXPECT_EQ(run_fibertwin("plan --hex 7", &out), 2) << out;
  EXPECT_EQ(run_fibertwin("plan --threads 257 --hex 7 --random-targets 1", &out), 2) << out;
  EXPECT_EQ(run_fibertwin("plan --threads -1 --hex 7 --random-targets 1", &out), 2) << out;
  EXPECT_EQ(run_fibertwin("frobnicate", &out), 2) << out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/o.csv"));
}

TEST(Cli, SceneCommandWritesCsvThatPlans) {
  const std::string dir = testing::temp_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("scene --hex 37 --random-targets 2 --layout-out " + dir +
                              "/l.csv --targets-out " + dir + "/t.csv",
                          &out),
            0)
      << out;
  const Layout layout = read_layout(dir + "/l.csv");
  const TargetSet targets = read_targets(dir + "/t.csv");
  EXPECT_EQ(layout.positioners.size(), 37u);
  EXPECT_GT(targets.targets.size(), 30u);
  for (const Target& t : targets.targets) EXPECT_TRUE(t.parity.has_value());
  ASSERT_EQ(run_fibertwin("plan --quiet --layout " + dir + "/l.csv --targets " + dir +
                              "/t.csv --out " + dir + "/b.csv",
                          &out),
            0)
      << out;
  ASSERT_EQ(run_fibertwin("check --quiet --layout " + dir + "/l.csv --targets " + dir +
                              "/t.csv --traj " + dir + "/b.csv",
                          &out),
            0)
      << out;
}

}  // namespace
}  // namespace fibertwin
