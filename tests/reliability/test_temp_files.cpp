// Test runs leave nothing behind in the temporary directory: a passing test's folders are
// removed, a failing test's kept to look at, and the fuzz replays remove their scratch files.
// Each case runs this binary again, one test of it, with a temporary directory of its own.
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

namespace fs = std::filesystem;

// Runs `filter` of this test binary with TMPDIR at `tmp` (and FIBERTWIN_FAIL_ON_PURPOSE if
// `fail`): its exit code.
int run_self(const std::string& filter, const fs::path& tmp, bool fail) {
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  return testing::run_command("TMPDIR='" + tmp.string() + "'" +
                              (fail ? " FIBERTWIN_FAIL_ON_PURPOSE=1" : "") + " '" + self +
                              "' --gtest_also_run_disabled_tests --gtest_filter=" + filter);
}

size_t entries(const fs::path& dir) {
  size_t count = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(dir)) ++count;
  return count;
}

// The child of the cases below (disabled: only they run it): a folder from temp_dir() with a
// file in it.
TEST(TempFiles, DISABLED_ChildMakesAFolder) {
  const std::string dir = testing::temp_dir();
  testing::write_text(dir + "/trajectory.csv", "id,t_s,alpha_deg,beta_deg\n");
  ASSERT_TRUE(fs::exists(dir + "/trajectory.csv"));
  if (std::getenv("FIBERTWIN_FAIL_ON_PURPOSE")) ADD_FAILURE() << "failing on purpose";
}

TEST(TempFiles, APassingTestsFoldersAreRemoved) {
  const fs::path tmp = testing::temp_dir();
  ASSERT_EQ(run_self("TempFiles.DISABLED_ChildMakesAFolder", tmp, false), 0);
  EXPECT_EQ(entries(tmp), 0u);
}

TEST(TempFiles, AFailingTestsFoldersAreKept) {
  const fs::path tmp = testing::temp_dir();
  ASSERT_NE(run_self("TempFiles.DISABLED_ChildMakesAFolder", tmp, true), 0);
  EXPECT_EQ(entries(tmp), 2u);  // its folder and the file in it
}

TEST(TempFiles, FuzzReplaysRemoveTheirScratchFiles) {
  const fs::path tmp = testing::temp_dir();
  ASSERT_EQ(run_self("FuzzRegressions.GeneratedSeedsAndDamagedCopiesRunClean", tmp, false), 0);
  EXPECT_EQ(entries(tmp), 0u);
}

}  // namespace
}  // namespace fibertwin
