#include "fuzz/targets.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <set>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include "models/error.h"
#include "planner/check.h"
#include "planner/planner.h"
#include "planner/report.h"
#include "scenes/desi.h"
#include "scenes/generate.h"
#include "scenes/moons.h"
#include "scenes/move_table.h"
#include "scenes/pfs.h"
#include "scenes/point_paths.h"
#include "scenes/recorded.h"
#include "scenes/sdssv.h"
#include "scenes/trajectory.h"
#include "scenes/validate.h"
#include "scenes/waveform.h"
#include "twin/closed_loop.h"

namespace fibertwin::fuzz {

namespace {

// The scratch paths this process made, removed when it exits normally (after a broken
// invariant it aborts, and they stay to look at).
struct Scratch {
  std::set<std::string> paths;
  ~Scratch() {
    for (const std::string& p : paths) {
      std::error_code ignored;
      std::filesystem::remove_all(p, ignored);
      std::filesystem::remove(p + ".journal", ignored);
    }
  }
};

// Readers take paths: one scratch file per process, rewritten for every input.
std::string scratch_file(const std::string& suffix) {
  static Scratch made;
  const char* dir = std::getenv("TMPDIR");
  const std::string path = std::string(dir && *dir ? dir : "/tmp") + "/fibertwin-fuzz-" +
                           std::to_string(::getpid()) + suffix;
  made.paths.insert(path);
  return path;
}

std::string as_file(const uint8_t* data, size_t size, const std::string& suffix) {
  const std::string path = scratch_file(suffix);
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

bool finite_json(const nlohmann::json& j) {
  if (j.is_null()) return false;
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_structured())
    for (const auto& item : j)
      if (!finite_json(item)) return false;
  return true;
}

[[noreturn]] void fail(const std::string& what) {
  std::cerr << "fuzz invariant broken: " << what << "\n";
  std::abort();
}

const Model& moons() {
  static const Model m = load_model("moons");
  return m;
}

// A fixed small layout the target and trajectory readers are checked against (ids 1..7).
const Layout& small_layout() {
  static const Layout l = hex_layout(7, moons().pitch_mm);
  return l;
}

const Model& sdssv() {
  static const Model m = load_model("sdssv");
  return m;
}

const Model& desi() {
  static const Model m = load_model("desi");
  return m;
}

// SDSS-V confSummary rows name robots by positionerId: a 19-unit layout gives ids 1..19.
const Layout& sdssv_layout() {
  static const Layout l = hex_layout(19, sdssv().pitch_mm);
  return l;
}

// Reads bytes from the fuzz input as a little decoder: zeros once the input runs out.
struct Bytes {
  const uint8_t* data;
  size_t size, at = 0;
  uint32_t u8() { return at < size ? data[at++] : 0u; }
  double unit() { return (u8() * 256.0 + u8()) / 65536.0; }  // [0, 1)
};

// Random small scenes (2-10 positioners) decoded from the bytes, planned with a step cap, then
// held to the planner's promises: zero collisions by the independent swept check and finite
// numbers everywhere.
void planner_target(const uint8_t* data, size_t size) {
  Bytes b{data, size};
  const Model& model = moons();
  const int n = 2 + static_cast<int>(b.u8() % 9);
  Layout layout = hex_layout(n, model.pitch_mm);
  layout.origin = "fuzz layout";
  for (LayoutEntry& e : layout.positioners) {
    e.base += Vec2(b.unit() - 0.5, b.unit() - 0.5) * 4.0;
    const uint32_t flags = b.u8();
    e.enabled = flags % 8 != 0;
    if (flags & 0x10)
      e.start = JointPose{model.alpha.min + b.unit() * (model.alpha.max - model.alpha.min),
                          model.beta.min + b.unit() * (model.beta.max - model.beta.min)};
  }
  TargetSet targets;
  targets.origin = "fuzz targets";
  for (const LayoutEntry& e : layout.positioners) {
    if (b.u8() % 4 == 0) continue;
    const double r =
        model.patrol_inner_mm() + b.unit() * (model.patrol_outer_mm() - model.patrol_inner_mm());
    const double th = b.unit() * 2 * 3.14159265358979323846;
    Target t;
    t.id = e.id;
    t.position = e.base + Vec2(r * std::cos(th), r * std::sin(th));
    const uint32_t p = b.u8() % 3;
    if (p == 1) t.parity = Parity::kR;
    if (p == 2) t.parity = Parity::kL;
    targets.targets.push_back(t);
  }
  PlannerParams params;
  params.max_time_s = 1.0 + 4.0 * b.unit();  // the step cap: at most 100 steps of 0.05 s
  params.threads = 1;
  const bool skip = b.u8() % 2 == 0;
  try {
    Scene scene = make_scene(model, layout, targets, "fuzz", skip);
    make_plannable(scene, skip);
    const Problem problem = make_problem(scene, params);
    const PlanResult result = plan(problem);
    for (size_t k = 0; k < result.trajectory.alpha.size(); ++k)
      if (!std::isfinite(result.trajectory.alpha[k]) || !std::isfinite(result.trajectory.beta[k]))
        fail("a non-finite angle in the trajectory");
    const CheckResult check = check_trajectory(scene, result.trajectory);
    // Accepted start contacts (both units disabled, never moving) are the only collisions allowed.
    for (const auto& c : check.collisions) {
      bool accepted = false;
      for (const auto& [i, j] : scene.accepted_start_contacts) {
        const int a = scene.layout.positioners[i].id, bb = scene.layout.positioners[j].id;
        accepted |= (c.id_a == a && c.id_b == bb) || (c.id_a == bb && c.id_b == a);
      }
      if (!accepted)
        fail("a collision between " + std::to_string(c.id_a) + " and " + std::to_string(c.id_b));
    }
    // nlohmann writes a non-finite double as null: the report must have neither.
    if (!finite_json(nlohmann::json::parse(plan_report_json(problem, result))))
      fail("a non-finite number (or null) in the report");
  } catch (const InputError&) {
    // An invalid scene (start poses colliding, ...) is a clean refusal.
  }
}

// The closed loop the checkpoint target resumes: 7 MOONS positioners, random targets (seed 1),
// one stuck joint and one lossy link, so that every section of a checkpoint has content.
struct LoopRun {
  Scene scene;
  Problem problem;
  ClosedLoopOptions options;
  std::string journal_bytes;  // the journal of the first 4 samples, restored before each input
};

const LoopRun& loop_run() {
  static const std::unique_ptr<LoopRun> run = [] {
    auto r = std::make_unique<LoopRun>();
    r->scene = make_scene(moons(), small_layout(), random_field(moons(), small_layout(), {}));
    PlannerParams params;
    params.async_guard = true;
    params.max_time_s = 2.0;
    r->problem = make_problem(r->scene, params);
    r->options.faults = {parse_fault_flag(Fault::Kind::kStuck, "2:beta:0.05"),
                         parse_fault_flag(Fault::Kind::kDropped, "3:0.5")};
    r->options.checkpoint = scratch_file(".ckpt");
    r->options.interrupt_after_steps = 3;
    (void)run_closed_loop(r->problem, r->options);
    std::ifstream in(r->options.checkpoint + ".journal", std::ios::binary);
    r->journal_bytes.assign(std::istreambuf_iterator<char>(in), {});
    return r;
  }();
  return *run;
}

// Writes the bytes into `dir` (a scratch folder of `tag`) as one file per name, split at lines
// "@@" (the last file takes the rest); files the bytes do not reach are removed. Returns `dir`.
std::string write_parts(const uint8_t* data, size_t size, const std::string& tag,
                        const std::vector<std::string>& names) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string dir = scratch_file(tag);
  std::filesystem::create_directories(dir);
  size_t from = 0;
  for (size_t part = 0; part < names.size(); ++part) {
    const std::string path = dir + "/" + names[part];
    std::filesystem::remove(path);
    if (from > text.size()) continue;
    size_t end = part + 1 < names.size() ? text.find("\n@@\n", from) : std::string::npos;
    if (end == std::string::npos) end = text.size();
    std::ofstream(path, std::ios::binary) << text.substr(from, end - from);
    from = end + 4;
  }
  return dir;
}

// The SDSS-V layout reader takes a folder: the bytes up to a line "@@" are positionerTable.csv,
// the rest wokCoords.csv (and a second "@@" starts fiducialCoords.csv).
void sdssv_layout_target(const uint8_t* data, size_t size) {
  const std::string dir = write_parts(
      data, size, "-sdssv", {"positionerTable.csv", "wokCoords.csv", "fiducialCoords.csv"});
  const Layout l = read_sdssv_layout(dir + "/positionerTable.csv");
  (void)make_scene(sdssv(), l, TargetSet{}, "", true);
}

// The PFS readers: the bytes up to a line "@@" are grandfibermap.txt, the next part fiducials.txt
// beside it, the next an extra table (fiducial_positions_*.csv or cobraInterference_*.csv), the
// rest black dots; the cobras without a target park on them.
void pfs_target(const uint8_t* data, size_t size) {
  static const Model model = load_model("pfs");
  const std::string dir = write_parts(
      data, size, "-pfs", {"grandfibermap.txt", "fiducials.txt", "extra.csv", "dots.csv"});
  std::vector<std::string> extra;
  if (std::filesystem::exists(dir + "/extra.csv")) extra.push_back(dir + "/extra.csv");
  const Layout l = read_pfs_layout(dir + "/grandfibermap.txt", extra);
  TargetSet t;
  if (std::filesystem::exists(dir + "/dots.csv"))
    t = park_behind_dots(read_black_dots(dir + "/dots.csv"), model, l, TargetSet{});
  (void)make_scene(model, l, std::move(t), "", true);
}

// A checkpoint as a reader: the bytes are the checkpoint of loop_run, resumed for one step.
void checkpoint_target(const uint8_t* data, size_t size) {
  const LoopRun& run = loop_run();
  {
    std::ofstream(run.options.checkpoint, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    std::ofstream(run.options.checkpoint + ".journal", std::ios::binary | std::ios::trunc)
        .write(run.journal_bytes.data(), static_cast<std::streamsize>(run.journal_bytes.size()));
  }
  ClosedLoopOptions o = run.options;
  o.resume = true;
  o.interrupt_after_steps = 1;
  const ClosedLoopResult r = run_closed_loop(run.problem, o);
  for (double a : r.trajectory.alpha)
    if (!std::isfinite(a)) fail("a non-finite angle after resuming");
}

}  // namespace

std::vector<std::string> generated_seeds(const std::string& target) {
  if (target == "waveform") {
    // The seven units of small_layout(), each with a short legal move.
    std::string w =
        "{\"format\": \"fibertwin-waveform/1\", \"rules\": \"moons-waveform\", \"model\": "
        "\"moons\", \"segment_s\": 0.125, \"alpha_steps_per_rev\": 43200, "
        "\"beta_steps_per_rev\": 32000, \"segments\": 4,\n\"positioners\": [\n";
    for (int id = 1; id <= 7; ++id)
      w += "{\"id\": " + std::to_string(id) +
           ", \"alpha_start_deg\": 90, \"beta_start_deg\": 180, \"alpha\": [0, 0, 0, 0], "
           "\"beta\": [" +
           (id % 2 ? "-70, -100, -70, 0" : "0, 0, 0, 0") + "]}" + (id < 7 ? ",\n" : "\n");
    // The same units' point lists on SDSS-V's rule set.
    std::string points =
        "{\"format\": \"fibertwin-points/1\", \"rules\": \"sdssv-trajectory\", \"model\": "
        "\"sdssv\", \"max_error_deg\": 0.1,\n\"positioners\": [\n";
    for (int id = 1; id <= 19; ++id)
      points += "{\"id\": " + std::to_string(id) +
                ", \"alpha\": [[0, 0], [5, 1.5]], \"beta\": [[180, 0], [180, 0.5], [170, 1.5]]}" +
                (id < 19 ? ",\n" : "\n");
    // DESI's move tables for a 7-unit hex: the odd units turn theta 20 deg at cruise and phi
    // 3 deg in creep after a pause, then back off and creep home.
    std::string tables =
        "{\"format\": \"fibertwin-move-table/1\", \"rules\": \"desi-move-table\", "
        "\"model\": \"desi\",\n\"positioners\": [\n";
    for (int id = 1; id <= 7; ++id)
      tables += "{\"id\": " + std::to_string(id) + ", \"start_deg\": [0, 180], " +
                (id % 2 ? "\"nrows\": 3, \"motor_steps_T\": [0, 1637, 10121], \"speed_mode_T\": "
                          "[\"creep\", \"cruise\", \"creep\"], \"motor_steps_P\": [0, -10121, "
                          "0], \"speed_mode_P\": [\"creep\", \"creep\", \"creep\"], "
                          "\"move_time\": [0, 1.124556, 1.124556], \"postpause\": [250, 10, 0]}"
                        : "\"nrows\": 0, \"motor_steps_T\": [], \"speed_mode_T\": [], "
                          "\"motor_steps_P\": [], \"speed_mode_P\": [], \"move_time\": [], "
                          "\"postpause\": []}") +
                (id < 7 ? ",\n" : "\n");
    return {w + "]}\n", points + "]}\n", tables + "]}\n"};
  }
  if (target != "checkpoint") return {};
  std::ifstream in(loop_run().options.checkpoint, std::ios::binary);
  return {std::string(std::istreambuf_iterator<char>(in), {})};
}

const std::vector<std::string>& target_names() {
  static const std::vector<std::string> names = {
      "layout", "targets",  "trajectory", "model", "moons_paf",  "moons_targets", "planner",
      "yanny",  "recorded", "faults",     "desi",  "checkpoint", "waveform",      "pfs"};
  return names;
}

void run_one(const std::string& target, const uint8_t* data, size_t size) {
  try {
    if (target == "layout") {
      const Layout l = read_layout(as_file(data, size, ".csv"));
      (void)make_scene(moons(), l, TargetSet{}, "", true);
    } else if (target == "targets") {
      TargetSet t = read_targets(as_file(data, size, ".csv"));
      (void)make_scene(moons(), small_layout(), std::move(t), "", true);
    } else if (target == "waveform") {
      const std::string file = as_file(data, size, ".json");
      if (is_point_paths_file(file)) {
        // Point lists read, checked against SDSS-V's rules and replayed on its small layout.
        const PointPaths p = read_point_paths(file);
        const Scene scene = make_scene(sdssv(), sdssv_layout(), TargetSet{});
        const bool legal = point_path_violations(scene, p).empty();
        const Trajectory tr = point_paths_trajectory(p, scene, "fuzz points");
        for (double a : tr.alpha)
          if (!std::isfinite(a)) fail("a non-finite angle replayed");
        if (legal) (void)check_trajectory(scene, tr);
        return;
      }
      if (is_move_table_file(file)) {
        // Move tables read, checked against DESI's rules and replayed on a 7-unit DESI hex.
        const MoveTable t = read_move_table(file);
        static const Scene scene = make_scene(desi(), hex_layout(7, desi().pitch_mm), TargetSet{});
        const bool legal = move_table_violations(scene, t).empty();
        const Trajectory tr = move_table_trajectory(t, scene, "fuzz move table");
        for (double a : tr.alpha)
          if (!std::isfinite(a)) fail("a non-finite angle replayed");
        if (legal) (void)check_trajectory(scene, tr);
        return;
      }
      // A waveform read, checked against the MOONS rules and replayed on the small layout.
      const Waveform w = read_waveform(file);
      (void)waveform_violations(moons(), w);
      const Scene scene = make_scene(moons(), small_layout(), TargetSet{});
      (void)check_trajectory(scene, waveform_trajectory(w, small_layout(), "fuzz waveform"));
    } else if (target == "trajectory") {
      const Trajectory tr = read_trajectory(as_file(data, size, ".csv"), small_layout());
      const Scene scene = make_scene(moons(), small_layout(), TargetSet{});
      (void)check_trajectory(scene, tr);
    } else if (target == "model") {
      const Model m =
          parse_model(std::string(reinterpret_cast<const char*>(data), size), "fuzz model");
      // A model that loads must give a plannable geometry: a 7-unit hex layout builds and plans.
      const Scene scene =
          make_scene(m, hex_layout(7, m.pitch_mm > 0 ? m.pitch_mm : 25.0), TargetSet{});
      PlannerParams params;
      params.max_time_s = 0.5;
      (void)plan(make_problem(scene, params));
    } else if (target == "moons_paf") {
      (void)read_moons_configuration(as_file(data, size, ".cfg"), moons());
    } else if (target == "moons_targets") {
      // Both line forms: by position against the 2016-like hex layout, and by id.
      TargetSet t = read_moons_targets(as_file(data, size, ".txt"), small_layout());
      (void)make_scene(moons(), small_layout(), std::move(t), "", true);
    } else if (target == "planner") {
      planner_target(data, size);
    } else if (target == "yanny") {
      // Yanny parsing and both SDSS-V field forms (confSummary, plug plate) on one reader.
      TargetSet t = read_sdssv_targets(as_file(data, size, ".par"), sdssv_layout(), &sdssv());
      (void)make_scene(sdssv(), sdssv_layout(), std::move(t), "", true);
    } else if (target == "recorded") {
      const RecordedField f = read_recorded_field(as_file(data, size, ".json"));
      (void)resolve_field_path(f, f.layout, "/nonexistent");
    } else if (target == "faults") {
      (void)read_faults(as_file(data, size, ".json"));
    } else if (target == "sdssv_layout") {
      sdssv_layout_target(data, size);
    } else if (target == "checkpoint") {
      checkpoint_target(data, size);
    } else if (target == "pfs") {
      pfs_target(data, size);
    } else if (target == "desi") {
      const Layout l = read_desi_layout(as_file(data, size, ".csv"), "");
      (void)make_scene(desi(), l, TargetSet{}, "", true);
    } else {
      fail("unknown fuzz target '" + target + "'");
    }
  } catch (const InputError&) {
    // A clean `file:line: message`: the expected end of bad input.
  }
}

}  // namespace fibertwin::fuzz
