// Every reader goes through the one gate of models/input_file.h: a FIFO, a directory, a file
// larger than the cap and (for text formats) a NUL byte are refused with the gate's message,
// the FIFO without being opened (opening one for reading waits for a writer: a hang). A new
// reader that skips the gate fails here: add it to `readers()`.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <thread>

#include <gtest/gtest.h>

#include "models/error.h"
#include "models/input_file.h"
#include "models/model.h"
#include "render/image.h"
#include "render/report.h"
#include "render/state.h"
#include "scenes/desi.h"
#include "scenes/generate.h"
#include "scenes/moons.h"
#include "scenes/recorded.h"
#include "scenes/scene.h"
#include "scenes/sdssv.h"
#include "scenes/trajectory.h"
#include "scenes/yanny.h"
#include "tests/testing/helpers.h"
#include "twin/faults.h"
#include "twin/internal/checkpoint.h"

namespace fibertwin {
namespace {

struct Reader {
  const char* name;
  bool text;  // NUL bytes refused
  std::function<void(const std::string&)> read;
};

std::vector<Reader> readers() {
  static const Model model = load_model("moons");
  static const Layout layout = hex_layout(7, model.pitch_mm);
  static const Scene scene = make_scene(model, layout, TargetSet{}, "gate");
  return {
      {"model JSON", true, [](const std::string& p) { load_model(p); }},
      {"layout CSV", true, [](const std::string& p) { read_layout(p); }},
      {"targets CSV", true, [](const std::string& p) { read_targets(p); }},
      {"trajectory CSV", true, [](const std::string& p) { read_trajectory(p, layout); }},
      {"MOONS configuration", true,
       [](const std::string& p) { read_moons_configuration(p, model); }},
      {"MOONS targets", true, [](const std::string& p) { read_moons_targets(p, layout); }},
      {"DESI metrology", true, [](const std::string& p) { read_desi_layout(p, p); }},
      {"SDSS-V positioner table", true, [](const std::string& p) { read_sdssv_layout(p); }},
      {"Yanny .par", true, [](const std::string& p) { read_yanny(p); }},
      {"SDSS-V targets", true, [](const std::string& p) { read_sdssv_targets(p, layout, &model); }},
      {"recorded field", true, [](const std::string& p) { read_recorded_field(p); }},
      {"faults", true, [](const std::string& p) { read_faults(p); }},
      {"checkpoint", true, [](const std::string& p) { read_checkpoint(p, "", 7, {}); }},
      {"twin report", true, [](const std::string& p) { render::read_contacts(p); }},
      {"plan report", true,
       [](const std::string& p) {
         render::ReportOptions o;
         o.plan_report = p;
         Trajectory one;  // a single sample at the start
         one.times = {0.0};
         one.positioners = scene.arms.size();
         for (const JointPose& q : scene.start) {
           one.alpha.push_back(q.alpha);
           one.beta.push_back(q.beta);
         }
         render::html_report(scene, one, o);
       }},
      {"PNG", false, [](const std::string& p) { render::read_png(p); }},
      {"twin journal", false, [](const std::string& p) { Journal(p, 7).resume(0); }},
  };
}

// Calls `r` on `path` and returns the InputError's message ("" if none was thrown). If the
// reader blocks on the FIFO, a writer is connected after 3 s to free it, and the test fails.
std::string refusal(const Reader& r, const std::string& path, bool fifo) {
  std::atomic<bool> done{false};
  std::atomic<bool> freed{false};
  std::thread unblock;
  if (fifo)
    unblock = std::thread([&] {
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(3);
      while (!done && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      while (!done) {
        const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK);
        if (fd >= 0) {
          freed = true;
          ::close(fd);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    });
  std::string message;
  try {
    r.read(path);
  } catch (const InputError& e) {
    message = e.what();
  } catch (const std::exception& e) {
    message = std::string("not an InputError: ") + e.what();
  }
  done = true;
  if (unblock.joinable()) unblock.join();
  EXPECT_FALSE(freed) << r.name << ": opened the FIFO and blocked until a writer came";
  return message;
}

class ReadGate : public ::testing::Test {
 protected:
  void SetUp() override { dir = testing::temp_dir(); }
  std::string dir;
};

TEST_F(ReadGate, AFifoIsRefusedWithoutOpeningIt) {
  const std::string fifo = dir + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const Reader& r : readers())
    EXPECT_NE(refusal(r, fifo, true).find("not a regular file"), std::string::npos) << r.name;
}

TEST_F(ReadGate, TheCommandsAnswerAFifoAtOnceWithExitCode3) {
  const std::string fifo = dir + "/fp-metrology.csv", par = dir + "/fifo.par";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ASSERT_EQ(::mkfifo(par.c_str(), 0600), 0);
  // Issue 15's cases: each hung until killed.
  for (const std::string& args :
       {"plan --model desi --layout " + fifo + " --random-targets 1 --out " + dir + "/t.csv",
        "plan --model sdssv --hex 7 --targets " + dir + "/fifo.par --out " + dir + "/t.csv",
        "regress " + fifo}) {
    std::string out;
    EXPECT_EQ(testing::run_fibertwin(args, &out), 3) << args << "\n" << out;
    EXPECT_NE(out.find("not a regular file"), std::string::npos) << args << "\n" << out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/t.csv"));
}

TEST_F(ReadGate, ADirectoryIsRefused) {
  for (const Reader& r : readers())
    EXPECT_NE(refusal(r, dir, false).find("not a regular file"), std::string::npos) << r.name;
}

TEST_F(ReadGate, AFileOverTheCapIsRefusedBeforeReading) {
  // Sparse: 600 MiB by its size, no disk used.
  const std::string huge = dir + "/huge";
  { std::ofstream(huge) << "{"; }
  ASSERT_EQ(::truncate(huge.c_str(), off_t{600} << 20), 0);
  for (const Reader& r : readers()) {
    std::string message;
    try {
      r.read(huge);
    } catch (const InputError& e) {
      message = e.what();
      EXPECT_EQ(e.code(), ExitCode::kTooLarge) << r.name;
    }
    EXPECT_NE(message.find("file too large"), std::string::npos) << r.name << ": " << message;
  }
}

TEST_F(ReadGate, ANulByteIsRefusedByEveryTextReader) {
  const std::string binary = dir + "/binary";
  testing::write_text(binary, std::string("id,x_mm,y_mm\n1,0\0,0\n", 21));
  for (const Reader& r : readers()) {
    if (!r.text) continue;
    EXPECT_NE(refusal(r, binary, false).find("binary data (a NUL byte)"), std::string::npos)
        << r.name;
  }
}

// Where the library code opens a file to read it. Each place is the gate or has a reason to be
// another; a reader written with its own ifstream, fopen or open fails here until it goes
// through the gate (and into readers() above) or is added to this list with its reason.
TEST_F(ReadGate, OnlyTheGateOpensFilesForReading) {
  const std::map<std::string, int> allowed = {
      {"models/input_file.cpp", 1},          // the gate
      {"scenes/atomic_file.cpp", 1},         // opens the temporary file it wrote, to fsync it
      {"planner/parallel.cpp", 1},           // /proc/loadavg for --threads 0
      {"tools/fibertwin/cmd_bench.cpp", 1},  // /proc/self/status for the peak memory
      {"twin/internal/checkpoint.cpp", 2},   // the journal: written, or after check_input_file
  };
  const std::regex opener(
      R"(std::ifstream|std::fstream|\bfopen\(|::open\(|\bopen\(\s*[a-z_.]+c_str)");
  std::map<std::string, int> found;
  const std::filesystem::path root = FIBERTWIN_SOURCE_DIR;
  for (const char* library : {"models", "scenes", "planner", "twin", "render", "tools"}) {
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root / library)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".h") continue;
      const std::string text = testing::read_text(entry.path().string());
      const int count = static_cast<int>(std::distance(
          std::sregex_iterator(text.begin(), text.end(), opener), std::sregex_iterator()));
      if (count > 0) found[std::filesystem::relative(entry.path(), root).string()] = count;
    }
  }
  EXPECT_EQ(found, allowed) << "a file is opened outside models/input_file.h's gate";
}

}  // namespace
}  // namespace fibertwin
