// Small helpers shared by the tests (style.md: write them once).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scenes/scene.h"

namespace fibertwin::testing {

/// The shared data folder, or "" when absent (tests then GTEST_SKIP with a message).
std::string shared_dir();
/// A path under shared/data/, or "" when the shared data is absent.
std::string shared_data(const std::string& relative);

/// A fresh empty temporary directory for one test.
std::string temp_dir();

/// Writes `text` to `path`.
void write_text(const std::string& path, const std::string& text);
std::string read_text(const std::string& path);

/// Runs the fibertwin binary with `args`; returns its exit code, stdout+stderr in `output`.
int run_fibertwin(const std::string& args, std::string* output = nullptr);
/// Runs a shell command the same way (stderr with stdout): its exit code.
int run_command(const std::string& shell_command, std::string* output = nullptr);

/// Starts the fibertwin binary with `args` in the background (output to /dev/null); returns its
/// pid, for tests that kill it.
int spawn_fibertwin(const std::vector<std::string>& args);

/// A layout entry (aggregate initialisation breaks whenever LayoutEntry grows a field).
LayoutEntry layout_entry(int id, Vec2 base, std::optional<JointPose> start = std::nullopt,
                         bool enabled = true, double orient = 0, long line = 0);

/// A target (aggregate initialisation breaks whenever Target grows a field).
Target target(int id, Vec2 position, std::optional<Parity> parity = std::nullopt, long line = 0);

/// A MOONS scene of `units` and `targets`, read as if from files of those names.
Scene moons_scene(std::vector<LayoutEntry> units, std::vector<Target> targets = {},
                  const std::string& layout_file = "test layout",
                  const std::string& targets_file = "test targets");

/// A generated MOONS scene: `n` positioners on the hex grid, a random field of `seed`.
Scene hex_scene(int n, uint64_t seed);

/// The MOONS 2016 scene with target set k (1..9); empty name when the data is absent.
Scene moons_2016_scene(int k);

}  // namespace fibertwin::testing

/// Expects `statement` to throw an exception whose what() contains `substring`.
#define FIBERTWIN_EXPECT_THROWS_MESSAGE(statement, exception_type, substring)               \
  do {                                                                                      \
    try {                                                                                   \
      statement;                                                                            \
      ADD_FAILURE() << "expected " #exception_type " containing \"" << (substring) << "\""; \
    } catch (const exception_type& e) {                                                     \
      EXPECT_NE(std::string(e.what()).find(substring), std::string::npos)                   \
          << "message: " << e.what();                                                       \
    }                                                                                       \
  } while (0)
