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

// The targets with seeds made in code run them clean, and clean on damaged copies (cut short,
// a byte flipped here and there): the harness itself works before libFuzzer runs it for hours.
TEST(FuzzRegressions, GeneratedSeedsAndDamagedCopiesRunClean) {
  int ran = 0;
  for (const std::string& target : fuzz::target_names())
    for (const std::string& seed : fuzz::generated_seeds(target)) {
      SCOPED_TRACE(target);
      ASSERT_FALSE(seed.empty());
      std::vector<std::string> inputs = {seed, seed.substr(0, seed.size() / 2), ""};
      for (size_t at : {size_t(10), seed.size() / 3, seed.size() - 5}) {
        std::string damaged = seed;
        damaged[at] = damaged[at] == '1' ? '9' : '1';
        inputs.push_back(damaged);
      }
      for (const std::string& in : inputs) {
        fuzz::run_one(target, reinterpret_cast<const uint8_t*>(in.data()), in.size());
        ++ran;
      }
    }
  EXPECT_GE(ran, 6);
}

}  // namespace
}  // namespace fibertwin
