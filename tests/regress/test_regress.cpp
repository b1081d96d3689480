// `fibertwin regress` as a user runs it: a stored outcome replays to the same digest on 1 and 2
// threads, a deliberate planner parameter change fails and names the field, --update rewrites.
#include <filesystem>

#include <gtest/gtest.h>

#include "scenes/recorded.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

using testing::run_fibertwin;

// A temporary fields folder with one small generated field (no shared data needed).
std::string small_field_dir() {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/hex19.json",
                      R"({"format": "fibertwin-field/1", "model": "moons", "layout": {"hex": 19},
                          "targets": {"random_seed": 5, "fill": 1.0}, "twin": true})");
  testing::write_text(dir + "/hex37.json",
                      R"({"format": "fibertwin-field/1", "model": "moons", "layout": {"hex": 37},
                          "targets": {"random_seed": 6, "fill": 0.8}})");
  return dir;
}

TEST(Regress, NewFieldsFailUntilUpdatedThenReplayOnOneAndTwoThreads) {
  const std::string dir = small_field_dir();
  std::string out;
  EXPECT_EQ(run_fibertwin("regress --fields-dir " + dir, &out), 1) << out;
  EXPECT_NE(out.find("new"), std::string::npos) << out;
  ASSERT_EQ(run_fibertwin("regress --update --fields-dir " + dir, &out), 0) << out;
  EXPECT_NE(out.find("update new outcome"), std::string::npos) << out;
  const RecordedField stored = read_recorded_field(dir + "/hex19.json");
  ASSERT_TRUE(stored.outcome.has_value());
  EXPECT_EQ(stored.outcome->twin, "clean");
  EXPECT_EQ(stored.outcome->check, "ok");
  EXPECT_EQ(stored.outcome->digest.size(), 16u);
  // Determinism: the stored digest comes back on 1 and on 2 threads.
  for (const char* threads : {"1", "2"}) {
    ASSERT_EQ(
        run_fibertwin("regress --threads " + std::string(threads) + " --fields-dir " + dir, &out),
        0)
        << out;
    EXPECT_NE(out.find("no regression"), std::string::npos) << out;
  }
  // A second update changes nothing.
  ASSERT_EQ(run_fibertwin("regress --update --fields-dir " + dir, &out), 0) << out;
  EXPECT_NE(out.find("updated 0 field(s)"), std::string::npos) << out;
}

TEST(Regress, APlannerParameterChangeFailsAndNamesTheField) {
  const std::string dir = small_field_dir();
  std::string out;
  ASSERT_EQ(run_fibertwin("regress --update --no-twin --fields-dir " + dir, &out), 0) << out;
  EXPECT_EQ(run_fibertwin("regress --no-twin --set repulsion_gain=0.2 --fields-dir " + dir, &out),
            1)
      << out;
  EXPECT_NE(out.find("REGRESSION in"), std::string::npos) << out;
  EXPECT_NE(out.find("hex19"), std::string::npos) << out;
  // The same change in a manifest's own parameters.
  std::string text = testing::read_text(dir + "/hex37.json");
  const size_t at = text.find("\"params\": {}");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 12, "\"params\": {\"repulsion_gain\": 0.2}");
  testing::write_text(dir + "/hex37.json", text);
  EXPECT_EQ(run_fibertwin("regress --no-twin --fields-dir " + dir, &out), 1) << out;
  EXPECT_NE(out.find("REGRESSION in 1 field(s): hex37"), std::string::npos) << out;
  // --update accepts it and prints what changed.
  ASSERT_EQ(run_fibertwin("regress --update --no-twin --fields-dir " + dir + " hex37", &out), 0)
      << out;
  EXPECT_NE(out.find("update digest:"), std::string::npos) << out;
  EXPECT_EQ(run_fibertwin("regress --no-twin --fields-dir " + dir, &out), 0) << out;
}

TEST(Regress, BadManifestsAndOptionsSayWhatToChange) {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/bad.json", R"({"format": "fibertwin-field/1", "model": "moons",
      "layout": {"hex": 7}, "targets": {"random_seed": 1}, "parms": {}})");
  std::string out;
  EXPECT_NE(run_fibertwin("regress --fields-dir " + dir, &out), 0);
  EXPECT_NE(out.find("unknown key 'parms'"), std::string::npos) << out;
  EXPECT_EQ(run_fibertwin("regress --set nonsense=1 --fields-dir " + small_field_dir(), &out), 3)
      << out;
  EXPECT_NE(out.find("unknown planner parameter 'nonsense'"), std::string::npos) << out;
}

TEST(Regress, TheRecordedSetReplaysAFieldOfTheRealData) {
  if (testing::shared_dir().empty()) GTEST_SKIP() << "../shared/data is absent: skipping";
  std::string out;
  EXPECT_EQ(run_fibertwin("regress moons-case-2fp-1 moons-2016-20pos-2 --threads 2", &out), 0)
      << out;
}

}  // namespace
}  // namespace fibertwin
