#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <optional>

#include "models/bodies.h"
#include "models/error.h"
#include "planner/check.h"
#include "planner/drive.h"
#include "planner/param_table.h"
#include "planner/report.h"
#include "scenes/atomic_file.h"
#include "scenes/validate.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/progress.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

struct PlanOptions {
  SceneOptions scene;
  PlannerParams params;
  std::string out = "traj.csv";
  std::string report;
  bool to_datum = false, round_trip = false;
  std::string back;    // --round-trip's way back; empty: beside --out
  bool drive = false;  // --drive: the move under the model's drive rule set
  bool quiet = false;
};

// `traj.csv` -> `traj.back.csv`, in the same directory.
std::string way_back_path(const std::string& out) {
  const std::filesystem::path p(out);
  return (p.parent_path() / (p.stem().string() + ".back" + p.extension().string())).string();
}

int run_plan(const PlanOptions& o) {
  const std::string back = o.round_trip ? (o.back.empty() ? way_back_path(o.out) : o.back) : "";
  if (o.round_trip && std::filesystem::path(back) == std::filesystem::path(o.out))
    throw InputError("--back: the way back would overwrite the move (" + o.out + ")",
                     ExitCode::kUsage);
  for (const std::string& path : {o.out, o.report, back})
    if (!path.empty()) check_writable(path);
  Scene scene = load_scene(o.scene);
  make_plannable(scene, o.scene.skip_invalid);
  const Problem problem = make_problem(scene, o.params);
  PlanResult result;
  {
    ProgressLine line("s of move planned", 0, !o.quiet);
    result = plan(
        problem, line.shown() ? ProgressFn([&line](double t, int converged, int targets) {
          line.update(t, std::to_string(converged) + "/" + std::to_string(targets) + " converged");
        })
                              : ProgressFn());
  }
  std::optional<DriveResult> driven;
  if (o.drive) {
    // The driver's move replaces the plan's, verified before it is written.
    driven = drive_in_place(scene, result, o.params);
  }
  // The way back is the move played backwards: it starts where the move ends (every converged
  // fiber on its target) and ends at the datum, collision free by the same guard.
  if (o.to_datum)
    write_trajectory(o.out, played_backwards(result.trajectory), scene.layout);
  else
    write_trajectory(o.out, result.trajectory, scene.layout);
  if (o.round_trip) write_trajectory(back, played_backwards(result.trajectory), scene.layout);
  if (!o.report.empty())
    write_file_atomically(o.report, [&](std::ostream& out) {
      out << plan_report_json(problem, result, driven ? &*driven : nullptr);
    });
  if (!o.quiet) {
    int targets = 0, converged = 0, deadlocked = 0, infeasible = 0;
    for (size_t i = 0; i < scene.arms.size(); ++i) {
      if (scene.target_of[i] < 0) continue;
      ++targets;
      converged += result.outcome[i] == Outcome::kConverged;
      deadlocked += result.outcome[i] == Outcome::kDeadlocked;
      infeasible += result.outcome[i] == Outcome::kInfeasible;
    }
    std::printf(
        "%s: %zu positioners, %d targets: %d converged (%.1f%%), %d deadlocked, %d infeasible\n",
        scene.name.c_str(), scene.arms.size(), targets, converged,
        targets ? 100.0 * converged / targets : 0.0, deadlocked, infeasible);
    std::printf(
        "makespan %.2f s (lower bound %.2f s), %d steps, %.3f s planning on %d thread(s), %s\n",
        result.makespan_s, problem.lower_bound_s, result.steps, result.plan_seconds,
        o.params.threads, result.stop_reason.c_str());
    std::printf("min clearance:");
    for (size_t l = 0; l < scene.model.layers.size(); ++l)
      std::printf(" %s %.3f mm", scene.model.layers[l].name.c_str(), result.min_clearance_mm[l]);
    std::printf("\n");
    // Hardware is built of the bodies, not of the envelope: say when the plan does not cover them.
    if (const std::vector<std::string> out = bodies_outside_envelope(scene.model); !out.empty())
      std::printf(
          "note: the model's 3-D bodies are not all inside its envelope (%s%s), so this plan "
          "is not proved clear of them: plan with --guard-bodies to keep them apart too "
          "(fibertwin model shows them; validate --bodies replays the move on them)\n",
          out.front().c_str(), out.size() > 1 ? " and more: the report lists them" : "");
    if (driven)
      std::printf(
          "drive %s: %d / %zu at their planned final poses in %.2f s (%zu segments), "
          "fiber within %.3f mm of the plan (mean of each unit's largest %.3f mm), "
          "%ld guard stops, %d leg(s), following the %s\n",
          scene.model.drive->name.c_str(), driven->landed, scene.arms.size(), driven->makespan_s,
          driven->trajectory.samples() - 1, driven->max_deviation_mm, driven->mean_deviation_mm,
          driven->guard_stops, driven->legs, driven->followed.c_str());
    if (const long parked = std::count(problem.parked.begin(), problem.parked.end(), 1))
      std::printf(
          "parked: %ld without a target moved out of a neighbour's target pose, listed in the "
          "report\n",
          parked);
    if (!scene.skipped.empty())
      std::printf("skipped: %zu, listed in the report\n", scene.skipped.size());
    if (o.to_datum)
      std::printf("way back to the datum (the move above played backwards, %.2f s): %s\n",
                  result.makespan_s, o.out.c_str());
    else
      std::printf("trajectory: %s\n", o.out.c_str());
    if (o.round_trip)
      std::printf("way back to the datum (%.2f s): %s\n", result.makespan_s, back.c_str());
    if (!o.report.empty()) std::printf("report: %s\n", o.report.c_str());
  }
  return 0;
}

}  // namespace

void add_plan_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd =
      app.add_subcommand("plan", "plan a collision-free move of every positioner to its target");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--out", o->out, "trajectory CSV to write")->capture_default_str();
  cmd->add_option("--report", o->report, "report JSON to write");
  add_threads_option(*cmd, o->params.threads, "worker threads");
  cmd->add_flag("--quiet", o->quiet, "print nothing but errors");
  cmd->add_flag(
      "--skip-invalid", o->scene.skip_invalid,
      "plan what can be planned: drop invalid targets, disable units whose start is invalid; "
      "the report lists them under 'skipped'");
  auto* to_datum = cmd->add_flag(
      "--to-datum", o->to_datum,
      "write the way back instead: from where the move ends (each converged fiber on its "
      "target) to the datum; check it with check --to-datum");
  auto* round_trip =
      cmd->add_flag("--round-trip", o->round_trip,
                    "write the move to --out and its way back to the datum to --back");
  cmd->add_option("--back", o->back,
                  "the way back of --round-trip (default: beside --out, NAME.back.csv)")
      ->needs(round_trip);
  to_datum->excludes(round_trip);
  cmd->add_flag("--drive", o->drive,
                "write the move as the model's driver runs it (its \"drive\" rule set: whole "
                "motor steps per segment, least speed, speed change, stops before reversing), "
                "verified by check; fibertwin export writes the waveform");
  add_planner_options(*cmd, o->params, kPlanFlag);
  cmd->add_option("--strategy", o->params.reverse,
                  "reverse: plan from the targets back to the start and play it backwards, then "
                  "forward for what is left; forward: the DNF from the start only")
      ->transform(CLI::CheckedTransformer(
          std::map<std::string, bool>{{"reverse", true}, {"forward", false}}, CLI::ignore_case))
      ->default_str("reverse");
  cmd->callback(guarded(exit_code, [o] { return run_plan(*o); }));
}

}  // namespace fibertwin::cli
