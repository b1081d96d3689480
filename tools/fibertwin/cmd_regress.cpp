// `fibertwin regress [FIELDS...]`: replays recorded fields (scenes/fields/) and compares each
// outcome with the stored one; `--update` rewrites the stored outcomes after a reviewed change.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "models/error.h"
#include "scenes/format.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/progress.h"
#include "tools/fibertwin/regress_runner.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

// Tolerances for a changed trajectory (docs/commands.md): no fewer converged targets, makespan
// at most 2% longer, clearance at most 5 µm smaller per layer; checker and twin must stay clean.
constexpr double kMakespanTolerance = 0.02;
constexpr double kClearanceToleranceMm = 0.005;

struct RegressOptions {
  std::vector<std::string> fields;
  std::string fields_dir = FIBERTWIN_FIELDS_DIR;
  std::string data = FIBERTWIN_SHARED_DATA;
  std::vector<std::string> set;
  ReplayOptions replay;
  bool update = false, tolerant = false;
  bool quiet = false;  ///< no progress line
};

double min_clearance(const RecordedOutcome& o) {
  double m = 1e300;
  for (const auto& [layer, c] : o.min_clearance_mm) m = std::min(m, c);
  return o.min_clearance_mm.empty() ? 0 : m;
}

// What got worse beyond the tolerances; empty when nothing did.
std::vector<std::string> regressions(const RecordedOutcome& before, const RecordedOutcome& after) {
  std::vector<std::string> why;
  if (after.converged < before.converged)
    why.push_back("converged " + std::to_string(before.converged) + " -> " +
                  std::to_string(after.converged));
  if (after.makespan_s > before.makespan_s * (1 + kMakespanTolerance) + 1e-9)
    why.push_back("makespan " + fixed(before.makespan_s, 2) + " -> " + fixed(after.makespan_s, 2) +
                  " s");
  for (const auto& [layer, c] : before.min_clearance_mm) {
    auto it = after.min_clearance_mm.find(layer);
    if (it == after.min_clearance_mm.end() || it->second < c - kClearanceToleranceMm)
      why.push_back(
          "clearance " + layer + " " + fixed(c, 3) + " -> " +
          (it == after.min_clearance_mm.end() ? std::string("missing") : fixed(it->second, 3)) +
          " mm");
  }
  if (after.check != "ok") why.push_back("check: " + after.check);
  if (after.twin != "clean" && after.twin != "not run") why.push_back("twin: " + after.twin);
  return why;
}

// Every stored value that differs, as "key: before -> after" lines, for --update.
std::vector<std::string> differences(const std::optional<RecordedOutcome>& b,
                                     const RecordedOutcome& a) {
  if (!b) return {"new outcome: digest " + a.digest};
  std::vector<std::string> d;
  auto add = [&d](const std::string& key, const std::string& x, const std::string& y) {
    if (x != y) d.push_back(key + ": " + x + " -> " + y);
  };
  add("positioners", std::to_string(b->positioners), std::to_string(a.positioners));
  add("targets", std::to_string(b->targets), std::to_string(a.targets));
  add("converged", std::to_string(b->converged), std::to_string(a.converged));
  if (b->unconverged_ids != a.unconverged_ids) d.push_back("unconverged_ids changed");
  add("makespan_s", fixed(b->makespan_s, 6), fixed(a.makespan_s, 6));
  for (const auto& [layer, c] : a.min_clearance_mm) {
    auto it = b->min_clearance_mm.find(layer);
    add("min_clearance_mm." + layer, it == b->min_clearance_mm.end() ? "-" : fixed(it->second, 6),
        fixed(c, 6));
  }
  add("steps", std::to_string(b->steps), std::to_string(a.steps));
  add("check", b->check, a.check);
  add("twin", b->twin, a.twin);
  add("digest", b->digest, a.digest);
  return d;
}

std::string field_path(const RegressOptions& o, const std::string& name) {
  if (std::filesystem::exists(name)) return name;
  const std::string in_dir = (std::filesystem::path(o.fields_dir) / (name + ".json")).string();
  if (std::filesystem::exists(in_dir)) return in_dir;
  throw InputError("no recorded field '" + name + "' (neither a file nor " + in_dir + ")",
                   ExitCode::kUsage);
}

int run_regress(RegressOptions& o) {
  o.replay.set = parse_set_options(o.set);
  o.replay.shared_data = o.data;
  std::vector<std::string> paths;
  if (o.fields.empty()) paths = list_recorded_fields(o.fields_dir);
  for (const std::string& f : o.fields) paths.push_back(field_path(o, f));
  if (paths.empty())
    throw InputError(o.fields_dir, 0, "no recorded fields (*.json)", ExitCode::kUsage);
  const bool have_data = std::filesystem::is_directory(o.data);

  std::printf("%-28s %6s %13s %15s %9s %-8s %-9s %6s  %s\n", "field", "units", "converged",
              "makespan s", "clear mm", "check", "twin", "time s", "status");
  std::vector<std::string> failed, updated;
  int skipped = 0;
  const auto start = std::chrono::steady_clock::now();
  ProgressLine line("fields", static_cast<double>(paths.size()), !o.quiet);
  double done = 0;
  for (const std::string& path : paths) {
    RecordedField field = read_recorded_field(path);
    if (field.needs_shared_data() && !have_data) {
      std::printf("%-28s skipped: needs the shared data, absent at %s\n", field.name.c_str(),
                  o.data.c_str());
      ++skipped;
      continue;
    }
    double seconds = 0;
    RecordedOutcome after;
    line.update(done++, field.name + " ...");  // cleared before the field's row is printed
    try {
      after = replay_recorded_field(field, o.replay, &seconds);
      line.clear();
    } catch (const std::exception& e) {
      line.clear();
      std::printf("%-28s ERROR: %s\n", field.name.c_str(), e.what());
      failed.push_back(field.name);
      continue;
    }
    const std::optional<RecordedOutcome>& before = field.outcome;
    // A twin verdict only compares when both runs made one.
    if (before && after.twin == "not run")
      after.twin = before->twin == "not run" ? after.twin : before->twin;
    std::string status;
    std::vector<std::string> why;
    if (!before) {
      status = "new";
    } else {
      why = regressions(*before, after);
      status = !why.empty() ? "REGRESSED" : before->digest == after.digest ? "ok" : "changed";
    }
    const std::string conv = (before ? std::to_string(before->converged) : "-") + "->" +
                             std::to_string(after.converged) + "/" + std::to_string(after.targets);
    const std::string mk =
        (before ? fixed(before->makespan_s, 2) : "-") + "->" + fixed(after.makespan_s, 2);
    std::printf("%-28s %6d %13s %15s %9s %-8s %-9s %6.1f  %s\n", field.name.c_str(),
                after.positioners, conv.c_str(), mk.c_str(), fixed(min_clearance(after), 3).c_str(),
                after.check == "ok" ? "ok" : "FAIL", after.twin.c_str(), seconds, status.c_str());
    for (const std::string& w : why) std::printf("    %s\n", w.c_str());
    if (o.update) {
      const std::vector<std::string> diff = differences(before, after);
      if (!diff.empty()) {
        field.outcome = after;
        write_recorded_field(field);
        updated.push_back(field.name);
        for (const std::string& d : diff) std::printf("    update %s\n", d.c_str());
      }
    } else if (status == "REGRESSED" || status == "new" || (status == "changed" && !o.tolerant)) {
      failed.push_back(field.name);
    }
  }
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%zu fields, %d skipped, %.1f s\n", paths.size(), skipped, total);
  if (o.update) {
    std::printf("updated %zu field(s)", updated.size());
    for (const std::string& n : updated) std::printf(" %s", n.c_str());
    std::printf("\n");
  }
  if (!failed.empty()) {
    std::printf("REGRESSION in %zu field(s):", failed.size());
    for (const std::string& n : failed) std::printf(" %s", n.c_str());
    std::printf("\n");
    return 1;
  }
  if (!o.update) std::printf("no regression\n");
  return 0;
}

}  // namespace

void add_regress_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RegressOptions>();
  CLI::App* cmd = app.add_subcommand(
      "regress", "replay recorded fields and compare with their stored outcomes");
  cmd->add_option("fields", o->fields,
                  "recorded fields: names in --fields-dir or manifest paths (default: all)");
  cmd->add_option("--fields-dir", o->fields_dir, "folder of recorded field manifests")
      ->capture_default_str();
  cmd->add_option("--data", o->data, "the shared data folder that \"shared:\" paths are under")
      ->capture_default_str();
  add_threads_option(*cmd, o->replay.threads, "worker threads");
  cmd->add_option("--set", o->set,
                  "override a planner parameter for this run, NAME=VALUE (repeatable)");
  cmd->add_flag("--quiet", o->quiet, "no progress line on the terminal (the table is printed)");
  cmd->add_flag("--update", o->update,
                "rewrite the stored outcomes that changed and print the differences");
  cmd->add_flag("--tolerant", o->tolerant,
                "accept a changed digest when the outcome is within the tolerances");
  cmd->add_flag("!--no-twin", o->replay.twin,
                "skip the twin replays (their stored verdicts are kept)");
  cmd->callback(guarded(exit_code, [o] { return run_regress(*o); }));
}

}  // namespace fibertwin::cli
