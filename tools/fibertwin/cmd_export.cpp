// `fibertwin export`: a trajectory as the positioner driver's waveform, a waveform checked
// against its rule set, and a waveform replayed as a trajectory (to check and validate it).
#include <cstdio>
#include <map>

#include "models/drive.h"
#include "models/error.h"
#include "models/units.h"
#include "planner/check.h"
#include "planner/move_table_export.h"
#include "planner/point_export.h"
#include "scenes/atomic_file.h"
#include "scenes/move_table.h"
#include "scenes/point_paths.h"
#include "scenes/waveform.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

struct ExportOptions {
  SceneOptions scene;
  std::string traj;    // convert this trajectory ...
  std::string check;   // ... or check this waveform ...
  std::string replay;  // ... or replay this one
  std::string format;  // empty: the model's rule set's own (moons-waveform or points)
  std::string out;
  bool quiet = false;
};

// Prints the violations (the first 50) and returns the exit code they make.
int report(const std::vector<WaveformViolation>& violations, bool quiet) {
  if (quiet) return violations.empty() ? 0 : static_cast<int>(ExitCode::kCollision);
  std::printf("violations: %zu\n", violations.size());
  for (size_t k = 0; k < violations.size() && k < 50; ++k)
    std::printf("  %s\n", violations[k].message().c_str());
  if (violations.size() > 50) std::printf("  ... %zu more\n", violations.size() - 50);
  return violations.empty() ? 0 : static_cast<int>(ExitCode::kCollision);
}

// The model's rule set is a point list (SDSS-V): any plan that passes check becomes one.
int run_points(const ExportOptions& o, const Scene& scene) {
  const DriveRules& rules = *scene.model.drive;
  if (!o.format.empty() && o.format != "points")
    throw InputError("export: the model's rule set " + rules.name +
                         " is a point list: --format points (or none)",
                     ExitCode::kUsage);
  if (!o.check.empty() || !o.replay.empty()) {
    const std::string& file = o.check.empty() ? o.replay : o.check;
    const PointPaths paths = read_point_paths(file);
    std::vector<WaveformViolation> v = point_path_violations(scene, paths);
    if (!o.check.empty()) {
      if (!o.quiet) {
        size_t points = 0;
        for (const PointPaths::Unit& u : paths.units)
          points += u.joint[0].size() + u.joint[1].size();
        std::printf("%s: %zu positioners, %zu points, rule set %s\n", file.c_str(),
                    paths.units.size(), points, rules.name.c_str());
      }
      const int code = report(v, o.quiet);
      if (!o.quiet) std::printf("%s\n", code == 0 ? "OK: every point keeps the rules" : "FAILED");
      return code;
    }
    if (!v.empty()) {
      if (!o.quiet) std::printf("%s breaks its rules; nothing written\n", file.c_str());
      return report(v, o.quiet);
    }
    const Trajectory tr = point_paths_trajectory(paths, scene, file);
    write_trajectory(o.out, tr, scene.layout);
    if (!o.quiet)
      std::printf("%s: replayed at %zu sample times, %.2f s: %s (check and validate it)\n",
                  file.c_str(), tr.samples(), tr.times.back(), o.out.c_str());
    return 0;
  }
  const Trajectory plan = read_trajectory(o.traj, scene.layout);
  const PointExport e = export_point_paths(scene, plan, 1, o.traj);
  write_point_paths(o.out, e.paths);
  if (!o.quiet)
    std::printf(
        "%s: %zu positioners, %zu points (%zu samples in the plan), within %.3f deg (%d "
        "positioners closer, to stay clear), collision free by check (min clearance %.4f mm): "
        "%s\n",
        o.traj.c_str(), e.paths.units.size(), e.points, 2 * plan.samples() * plan.positioners,
        rules.max_error / kRadPerDeg, e.tightened, e.min_clearance_mm, o.out.c_str());
  return 0;
}

// The model's rule set is DESI's move tables: any plan that passes check becomes one, made to
// its firmware's rows and proved again by replaying them.
int run_move_table(const ExportOptions& o, const Scene& scene) {
  const DriveRules& rules = *scene.model.drive;
  if (!o.format.empty() && o.format != "desi-move-table")
    throw InputError("export: the model's rule set " + rules.name +
                         " is a move table: --format desi-move-table (or none)",
                     ExitCode::kUsage);
  if (!o.check.empty() || !o.replay.empty()) {
    const std::string& file = o.check.empty() ? o.replay : o.check;
    const MoveTable table = read_move_table(file);
    const std::vector<WaveformViolation> v = move_table_violations(scene, table);
    if (!o.check.empty()) {
      if (!o.quiet) {
        size_t rows = 0;
        for (const MoveTable::Unit& u : table.units) rows += u.rows.size();
        std::printf("%s: %zu positioners, %zu rows, rule set %s\n", file.c_str(),
                    table.units.size(), rows, rules.name.c_str());
      }
      const int code = report(v, o.quiet);
      if (!o.quiet) std::printf("%s\n", code == 0 ? "OK: every row keeps the rules" : "FAILED");
      return code;
    }
    if (!v.empty()) {
      if (!o.quiet) std::printf("%s breaks its rules; nothing written\n", file.c_str());
      return report(v, o.quiet);
    }
    const Trajectory tr = move_table_trajectory(table, scene, file);
    write_trajectory(o.out, tr, scene.layout);
    if (!o.quiet)
      std::printf(
          "%s: replayed as the firmware runs it, %.3f s in samples of %.3f s: %s (check "
          "and validate it)\n",
          file.c_str(), tr.times.back(), kMoveTableSampleS, o.out.c_str());
    return 0;
  }
  const Trajectory plan = read_trajectory(o.traj, scene.layout);
  const MoveTableExport e = export_move_table(scene, plan, 1, o.traj);
  write_move_table(o.out, e.table, rules);
  if (!o.quiet)
    std::printf(
        "%s: %zu positioners, %zu rows (at most %zu of %d in a table; %d positioners given "
        "shorter rows to stay clear, %zu without antibacklash), %.2f s as the firmware runs it "
        "(plan %.2f s), collision free by check (min clearance %.4f mm at the replay's samples, "
        "%.4f mm for the motion between them; %d rounds): %s\n",
        o.traj.c_str(), e.table.units.size(), e.rows, e.max_rows, rules.max_rows, e.refined,
        e.backlash_skipped.size(), e.makespan_s, plan.times.back(), e.min_clearance_mm,
        e.min_clearance_mm - 2 * e.margin_mm, e.rounds, o.out.c_str());
  return 0;
}

int run_export(const ExportOptions& o) {
  const int modes = !o.traj.empty() + !o.check.empty() + !o.replay.empty();
  if (modes != 1)
    throw InputError("export: give one of --traj (convert), --check or --replay", ExitCode::kUsage);
  if (o.check.empty() && o.out.empty())
    throw InputError("export: --out is required with --traj and --replay", ExitCode::kUsage);
  if (!o.out.empty()) check_writable(o.out);
  const Scene scene = load_scene(o.scene);
  if (!scene.model.drive)
    throw InputError("export: the model '" + scene.model.name +
                         "' has no drive rule set (a \"drive\" object, docs/formats.md)",
                     ExitCode::kUsage);
  if (scene.model.drive->kind == DriveRules::Kind::kPoints) return run_points(o, scene);
  if (scene.model.drive->kind == DriveRules::Kind::kMoveTable) return run_move_table(o, scene);
  const DriveRules& rules = segment_rules(scene.model, "export");
  if (!o.format.empty() && o.format != "moons-waveform" && o.format != "steps-table")
    throw InputError("export: --format " + o.format + " is not one of the model's rule set " +
                         rules.name + " (moons-waveform or steps-table)",
                     ExitCode::kUsage);
  const WaveformFormat format =
      o.format == "steps-table" ? WaveformFormat::kStepsTable : WaveformFormat::kMoons;
  if (!o.check.empty()) {
    const Waveform w = read_waveform(o.check);
    if (!o.quiet)
      std::printf("%s: %zu positioners, %zu segments of %.3f s, rule set %s\n", o.check.c_str(),
                  w.units.size(), w.segments(), w.segment_s, rules.name.c_str());
    const std::vector<WaveformViolation> v = waveform_violations(scene.model, w);
    const int code = report(v, o.quiet);
    if (!o.quiet) std::printf("%s\n", code == 0 ? "OK: every segment keeps the rules" : "FAILED");
    return code;
  }
  if (!o.replay.empty()) {
    const Waveform w = read_waveform(o.replay);
    const Trajectory tr = waveform_trajectory(w, scene.layout, o.replay);
    write_trajectory(o.out, tr, scene.layout);
    if (!o.quiet)
      std::printf("%s: %zu segments replayed, %.2f s: %s (check and validate it)\n",
                  o.replay.c_str(), w.segments(), tr.times.back(), o.out.c_str());
    return 0;
  }
  // A waveform is written only when every segment keeps the rules and the move it replays is
  // collision free: what reaches the electronics is what was checked.
  const Trajectory tr = read_trajectory(o.traj, scene.layout);
  const WaveformConversion c = waveform_from_trajectory(scene, tr);
  std::vector<WaveformViolation> v = c.violations;
  if (v.empty()) v = waveform_violations(scene.model, c.waveform);
  if (!v.empty()) {
    if (!o.quiet)
      std::printf(
          "%s does not keep the rule set %s (plan it with plan --drive); nothing "
          "written\n",
          o.traj.c_str(), rules.name.c_str());
    return report(v, o.quiet);
  }
  const CheckResult check =
      check_trajectory(scene, waveform_trajectory(c.waveform, scene.layout, o.traj), 1);
  if (!check.collisions.empty())
    throw InputError(o.traj, 0,
                     "the waveform's move collides (" + std::to_string(check.collisions.size()) +
                         " pairs, fibertwin check --traj lists them); nothing written",
                     ExitCode::kCollision);
  write_waveform(o.out, c.waveform, format);
  if (!o.quiet)
    std::printf("%s: %zu positioners, %zu segments of %.3f s, every rule of %s kept: %s\n",
                o.traj.c_str(), c.waveform.units.size(), c.waveform.segments(),
                c.waveform.segment_s, rules.name.c_str(), o.out.c_str());
  return 0;
}

}  // namespace

void add_export_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "write a trajectory as the driver's move (--traj: a waveform of a plan --drive, or the "
      "point lists or move tables of any plan), check one against the model's rule set (--check), "
      "or replay "
      "one as a trajectory (--replay)");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--traj", o->traj, "trajectory CSV to convert");
  cmd->add_option("--check", o->check, "waveform to check: every violating segment and rule");
  cmd->add_option("--replay", o->replay, "waveform to write back as a trajectory (--out)");
  cmd->add_option("--format", o->format,
                  "moons-waveform (JSON, the driver's segments) or steps-table (CSV id,motor,t_s,"
                  "steps) for a segment rule set; points (per joint [degrees, seconds] lists) "
                  "for a point-list one (sdssv); desi-move-table (DESI's rows of motor steps and "
                  "pauses) for a move-table one (desi). Default: the model's own; --check and "
                  "--replay read the JSON forms")
      ->check(CLI::IsMember({"moons-waveform", "steps-table", "points", "desi-move-table"},
                            CLI::ignore_case));
  cmd->add_option("--out", o->out, "the file to write");
  cmd->add_flag("--quiet", o->quiet, "print nothing; the exit code says it");
  cmd->callback(guarded(exit_code, [o] { return run_export(*o); }));
}

}  // namespace fibertwin::cli
