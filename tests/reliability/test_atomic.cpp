// Outputs are atomic (issue 6 point 2): a large `fibertwin plan` writing over an existing
// trajectory is killed with SIGKILL at several moments, among them while it writes; the file
// must be the old one or a complete new one, never a partial one, and the next run removes the
// temporary file the killed run left. A `fibertwin twin` run killed again and again resumes
// from its checkpoint and writes the whole move (point 5).
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/generate.h"
#include "scenes/trajectory.h"
#include "tests/testing/helpers.h"

namespace fibertwin {
namespace {

namespace fs = std::filesystem;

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
                                    "--no-finish",  // the write is under test, not the searches
                                    "--no-greedy-way-back",  // nor the second way back
                                    "--quiet",
                                    "--out",
                                    out};
  };
  const Layout layout = hex_layout(n, load_model("moons").pitch_mm);
  // The old file: a complete plan of another field.
  {
    const pid_t pid = testing::spawn_fibertwin(args(2));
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
    const pid_t pid = testing::spawn_fibertwin(args(1));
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
  const pid_t pid = testing::spawn_fibertwin(args(1));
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

// The checkpoint's step, or -1 while there is none (it is replaced atomically: never partial).
long checkpoint_step(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return -1;
  const std::string text = testing::read_text(path);
  const auto at = text.find("\"step\":");
  return at == std::string::npos ? -1 : std::stol(text.substr(at + 7));
}

TEST(Atomic, KilledTwinRunResumesFromItsCheckpointAndFinishesWhole) {
  const std::string dir = testing::temp_dir();
  const std::string ckpt = dir + "/run.ckpt", out = dir + "/traj.csv", report = dir + "/r.json";
  std::vector<std::string> args = {
      "twin",  "--hex",   "61",     "--random-targets", "2",        "--drop",
      "3:0.3", "--delay", "4:0.03", "--stuck",          "5:beta:1", "--checkpoint",
      ckpt,    "--out",   out,      "--report",         report,     "--quiet"};
  auto wait_for_step = [&](pid_t pid, long step) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(600);
    while (std::chrono::steady_clock::now() < give_up && checkpoint_step(ckpt) < step) {
      if (::waitpid(pid, nullptr, WNOHANG) == pid) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return true;
  };
  // Killed once a checkpoint exists, then its resumptions are killed in turn: at a later step,
  // at once (before it wrote anything), and at a later step again.
  pid_t pid = testing::spawn_fibertwin(args);
  ASSERT_TRUE(wait_for_step(pid, 30)) << "the run ended before step 30";
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  EXPECT_FALSE(fs::exists(out)) << "a killed run wrote its output";
  args.push_back("--resume");
  for (const long step : {80L, -1L, 140L}) {
    const long before = checkpoint_step(ckpt);
    ASSERT_GE(before, 30);
    pid = testing::spawn_fibertwin(args);
    if (step > 0) {
      ASSERT_TRUE(wait_for_step(pid, step)) << "the run ended before step " << step;
    }
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    EXPECT_GE(checkpoint_step(ckpt), before) << "a resumed run went back";
  }
  std::string text;
  const std::string command = [&] {
    std::string c;
    for (const std::string& a : args) c += a + " ";
    return c;
  }();
  ASSERT_EQ(testing::run_fibertwin(command, &text), 0) << text;
  // The whole move, from t = 0, passes the swept checker; the checkpoint is gone.
  ASSERT_EQ(
      testing::run_fibertwin("check --hex 61 --random-targets 2 --quiet --traj " + out, &text), 0)
      << text;
  EXPECT_GE(nlohmann::json::parse(testing::read_text(report))["resumed_at_step"].get<long>(), 140);
  EXPECT_FALSE(fs::exists(ckpt));
  EXPECT_FALSE(fs::exists(ckpt + ".journal"));
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "traj.csv" || name == "r.json") << "stray file " << name;
  }
}

}  // namespace
}  // namespace fibertwin
