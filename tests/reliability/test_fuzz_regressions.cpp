// Replays every input kept under tests/fuzz_regressions/<target>/ through its fuzz target: a
// crash the fuzzers found once stays fixed.
#include <filesystem>

#include <gtest/gtest.h>

#include "fuzz/targets.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

TEST(FuzzRegressions, EveryKeptInputRunsClean) {
  namespace fs = std::filesystem;
  const fs::path root = FIBERTWIN_FUZZ_REGRESSIONS;
  int replayed = 0;
  for (const std::string& target : fuzz::target_names()) {
    if (!fs::is_directory(root / target)) continue;
    for (const auto& entry : fs::directory_iterator(root / target)) {
      const std::string bytes = testing::read_text(entry.path().string());
      SCOPED_TRACE(entry.path().string());
      fuzz::run_one(target, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
      ++replayed;
    }
  }
  EXPECT_GT(replayed, 0) << "no regression inputs under " << root;
}

}  // namespace
}  // namespace fibertwin
