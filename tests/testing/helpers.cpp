#include "tests/testing/helpers.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>
#include <vector>

#include "models/model.h"
#include "scenes/generate.h"

namespace fibertwin::testing {

std::string shared_dir() {
  const std::filesystem::path p(FIBERTWIN_SHARED_DIR);
  return std::filesystem::exists(p / "data") ? p.string() : std::string();
}

std::string shared_data(const std::string& relative) {
  const std::string dir = shared_dir();
  return dir.empty() ? std::string() : dir + "/data/" + relative;
}

namespace {

// The folders temp_dir() made during the running test: removed when it passes (a failing test's
// are kept to look at), so repeated test runs do not fill the temporary directory.
std::vector<std::filesystem::path>& made_this_test() {
  static std::vector<std::filesystem::path> made;
  return made;
}

class RemoveTempDirs : public ::testing::EmptyTestEventListener {
  void OnTestEnd(const ::testing::TestInfo& info) override {
    if (!info.result()->Failed())
      for (const std::filesystem::path& p : made_this_test()) {
        std::error_code ignored;
        std::filesystem::remove_all(p, ignored);
      }
    made_this_test().clear();
  }
};

// gtest_main runs the tests: the listener is appended before it starts them.
const bool kRemovesTempDirs = [] {
  ::testing::UnitTest::GetInstance()->listeners().Append(new RemoveTempDirs);
  return true;
}();

}  // namespace

std::string temp_dir() {
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  for (char& c : name)
    if (c == '/') c = '_';
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() /
      ("fibertwin-" + std::to_string(::getpid()) + "-" + name + "-" + std::to_string(counter++));
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  made_this_test().push_back(p);
  return p.string();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

int run_fibertwin(const std::string& args, std::string* output) {
  return run_command(std::string(FIBERTWIN_BINARY) + " " + args, output);
}

int run_command(const std::string& shell_command, std::string* output) {
  const std::string command = shell_command + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return -1;
  std::string text;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) text.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  if (output) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int spawn_fibertwin(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    static std::string binary = FIBERTWIN_BINARY;
    argv.push_back(binary.data());
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) ::dup2(null, 1), ::dup2(null, 2);
    ::execv(binary.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

LayoutEntry layout_entry(int id, Vec2 base, std::optional<JointPose> start, bool enabled,
                         double orient, long line) {
  LayoutEntry e;
  e.id = id;
  e.base = base;
  e.start = start;
  e.enabled = enabled;
  e.orient = orient;
  e.line = line;
  return e;
}

Target target(int id, Vec2 position, std::optional<Parity> parity, long line) {
  Target t;
  t.id = id;
  t.position = position;
  t.parity = parity;
  t.line = line;
  return t;
}

Scene moons_scene(std::vector<LayoutEntry> units, std::vector<Target> targets,
                  const std::string& layout_file, const std::string& targets_file) {
  Layout l;
  l.origin = layout_file;
  l.positioners = std::move(units);
  TargetSet t;
  t.origin = targets_file;
  t.targets = std::move(targets);
  return make_scene(load_model("moons"), l, t, "test");
}

Scene hex_scene(int n, uint64_t seed) {
  const Model model = load_model("moons");
  const Layout layout = hex_layout(n, model.pitch_mm);
  FieldOptions field;
  field.seed = seed;
  return make_scene(model, layout, random_field(model, layout, field),
                    "hex" + std::to_string(n) + " seed " + std::to_string(seed));
}

Scene moons_2016_scene(int k) {
  const std::string dir = shared_data("moons/from_Stefano/1006Pos/");
  if (dir.empty()) return Scene{};
  const Model model = load_model("moons");
  Layout layout = read_any_layout(dir + "mpmcfgINSfps_2016_07_25.cfg", model);
  TargetSet targets = read_any_targets(dir + "output_" + std::to_string(k) + ".txt", layout);
  return make_scene(model, layout, targets, "moons 2016 field " + std::to_string(k));
}

}  // namespace fibertwin::testing
