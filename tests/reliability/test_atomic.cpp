// Outputs are atomic (issue 6 point 2): a large `fibertwin plan` writing over an existing
// trajectory is killed with SIGKILL at several moments, among them while it writes; the file
// must be the old one or a complete new one, never a partial one, and the next run removes the
// temporary file the killed run left.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>

#include "scenes/generate.h"
#include "scenes/trajectory.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

namespace fs = std::filesystem;

// Starts `fibertwin plan` with `args` (split on spaces) in the background; returns its pid.
pid_t spawn_plan(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    static std::string binary = FIBERTWIN_BINARY;
    argv.push_back(binary.data());
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

// The temporary file of writer `pid` for `path`, if any.
std::string temporary_of(const std::string& path, pid_t pid) {
  return path + ".tmp" + std::to_string(pid);
}

TEST(Atomic, KilledPlanLeavesTheOldOrTheCompleteNewTrajectory) {
  const std::string dir = testing::temp_dir();
  const std::string out = dir + "/traj.csv";
  // A large plan whose write takes a noticeable time (~2 million rows), capped to stay quick.
  const int n = 5000;
  auto args = [&](int seed) {
    return std::vector<std::string>{"plan",
                                    "--hex",
                                    std::to_string(n),
                                    "--random-targets",
                                    std::to_string(seed),
                                    "--max-time",
                                    "4",
                                    "--quiet",
                                    "--out",
                                    out};
  };
  const Layout layout = hex_layout(n, load_model("moons").pitch_mm);
  // The old file: a complete plan of another field.
  {
    const pid_t pid = spawn_plan(args(2));
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  }
  const std::string old_text = testing::read_text(out);
  ASSERT_FALSE(old_text.empty());

  // Kill moments: fixed delays, and as soon as the temporary file appears or has grown (the
  // write itself).
  struct Moment {
    int delay_ms;
    size_t tmp_bytes;
  };  // tmp_bytes > 0: wait for the temporary
  const std::vector<Moment> moments = {{0, 0}, {50, 0},      {300, 0},
                                       {0, 1}, {0, 1 << 20}, {0, 8 << 20}};
  int during_write = 0, replaced = 0;
  for (const Moment& m : moments) {
    const pid_t pid = spawn_plan(args(1));
    const std::string tmp = temporary_of(out, pid);
    if (m.tmp_bytes > 0) {
      // Poll until the writer's temporary has the size wanted (or the process ended).
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(600);
      while (std::chrono::steady_clock::now() < give_up) {
        std::error_code ec;
        if (fs::exists(tmp, ec) && fs::file_size(tmp, ec) >= m.tmp_bytes && !ec) break;
        if (::waitpid(pid, nullptr, WNOHANG) == pid) break;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      during_write += fs::exists(tmp);
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(m.delay_ms));
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    const std::string now = testing::read_text(out);
    if (now == old_text) continue;
    // Not the old one: it must be the complete new one, every line whole.
    ++replaced;
    ASSERT_FALSE(now.empty());
    EXPECT_EQ(now.back(), '\n');
    EXPECT_NO_THROW(read_trajectory(out, layout))
        << "moment " << m.delay_ms << " ms / " << m.tmp_bytes << " B";
  }
  EXPECT_GT(during_write, 0) << "no kill landed while the temporary was being written";

  // Left-overs are only killed runs' temporaries; the next complete run removes them.
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name == "traj.csv") continue;
    EXPECT_EQ(name.rfind("traj.csv.tmp", 0), 0u) << "stray file " << name;
  }
  const pid_t pid = spawn_plan(args(1));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_NO_THROW(read_trajectory(out, layout));
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir))
    left.push_back(entry.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"traj.csv"});
  (void)replaced;
}

}  // namespace
}  // namespace fibertwin
