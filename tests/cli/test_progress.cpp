// The progress line of the long commands: on a terminal it shows (counts, rate, time left), under
// --quiet or into a pipe or file nothing of it is written. The terminal is a pseudo-terminal.
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

// Runs the fibertwin binary with `args` on a pseudo-terminal; returns what it wrote there
// (stdout and stderr) and stores the exit code.
std::string on_terminal(const std::vector<std::string>& args, int* exit_code) {
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid == 0) {
    std::vector<char*> argv;
    std::string binary = FIBERTWIN_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  std::string out;
  char buffer[4096];
  for (;;) {
    const ssize_t got = ::read(master, buffer, sizeof buffer);
    if (got > 0) {
      out.append(buffer, static_cast<size_t>(got));
    } else if (got < 0 && errno == EINTR) {
      continue;
    } else {
      break;  // EIO once the child has closed the terminal
    }
  }
  ::close(master);
  int status = 0;
  ::waitpid(pid, &status, 0);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return out;
}

class Progress : public ::testing::Test {
 protected:
  void SetUp() override { dir = testing::temp_dir(); }
  std::string dir;
};

TEST_F(Progress, ACampaignShowsItsFieldsOnATerminalAndNothingUnderQuiet) {
  int code = -1;
  const std::vector<std::string> args = {"campaign", "--hex", "19", "--seeds", "1", "3"};
  const std::string shown = on_terminal(args, &code);
  ASSERT_EQ(code, 0) << shown;
  EXPECT_NE(shown.find("3/3 fields (100 %)"), std::string::npos) << shown;
  EXPECT_NE(shown.find("s left"), std::string::npos) << shown;
  std::vector<std::string> quiet = args;
  quiet.push_back("--quiet");
  const std::string silent = on_terminal(quiet, &code);
  ASSERT_EQ(code, 0) << silent;
  EXPECT_EQ(silent.find("/3 fields"), std::string::npos) << silent;
  EXPECT_EQ(silent.find("\33[K"), std::string::npos) << silent;
}

TEST_F(Progress, PlanValidateTwinAndRenderShowTheirsOnATerminal) {
  int code = -1;
  const std::string traj = dir + "/t.csv";
  const std::vector<std::string> scene = {"--hex", "37", "--random-targets", "2"};
  auto with = [&](std::vector<std::string> head, std::vector<std::string> tail) {
    head.insert(head.end(), scene.begin(), scene.end());
    head.insert(head.end(), tail.begin(), tail.end());
    return head;
  };
  std::string out = on_terminal(with({"plan"}, {"--out", traj}), &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("s of move planned"), std::string::npos) << out;
  EXPECT_NE(out.find("converged"), std::string::npos) << out;
  out = on_terminal(with({"validate"}, {"--traj", traj}), &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("s of move replayed"), std::string::npos) << out;
  out = on_terminal(with({"twin"}, {"--out", dir + "/loop.csv"}), &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find(" steps ("), std::string::npos) << out;
  EXPECT_NE(out.find("on target"), std::string::npos) << out;
  out = on_terminal(
      with({"render"}, {"--traj", traj, "--png", dir + "/frames", "--fps", "1", "--size", "64x48"}),
      &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find(" frames (100 %)"), std::string::npos) << out;
}

TEST_F(Progress, RegressShowsTheFieldItRunsAndErasesItBeforeItsRow) {
  int code = -1;
  const std::string out =
      on_terminal({"regress", "moons-case-2fp-1", "moons-hex-61-fill0.5"}, &code);
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("0/2 fields (  0 %)"), std::string::npos) << out;
  EXPECT_NE(out.find("moons-case-2fp-1 ..."), std::string::npos) << out;
  // Erased (\r, clear to the end of the line) before the row of the field it announced.
  const size_t erased = out.find("\r\33[K", out.find("moons-case-2fp-1 ..."));
  ASSERT_NE(erased, std::string::npos) << out;
  EXPECT_EQ(out.compare(erased + 4, 16, "moons-case-2fp-1"), 0) << out;
}

TEST_F(Progress, NothingOfItGoesToAPipe) {
  std::string out;
  ASSERT_EQ(
      testing::run_fibertwin("plan --hex 37 --random-targets 2 --out " + dir + "/t.csv", &out), 0)
      << out;
  EXPECT_EQ(out.find("\33[K"), std::string::npos) << out;
  EXPECT_EQ(out.find("s of move planned"), std::string::npos) << out;
  ASSERT_EQ(testing::run_fibertwin("campaign --hex 19 --seeds 1 2", &out), 0) << out;
  EXPECT_EQ(out.find("/2 fields"), std::string::npos) << out;
}

}  // namespace
}  // namespace fibertwin
