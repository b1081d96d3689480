// `fibertwin twin`: the DNF planner in closed loop with the Bullet twin, with injected faults.
#include <cstdio>
#include <memory>
#include <string>
#include <utility>

#include "models/error.h"
#include "planner/param_table.h"
#include "planner/problem.h"
#include "scenes/atomic_file.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/progress.h"
#include "tools/fibertwin/scene_options.h"
#include "twin/closed_loop.h"
#include "twin/report.h"

namespace fibertwin::cli {

namespace {

struct TwinCommandOptions {
  SceneOptions scene;
  std::string out, report, faults_file;
  std::vector<std::string> stuck, disable, slow, drop, delay;
  ClosedLoopOptions loop;
  PlannerParams params;
  bool sync_guard = false;
  bool quiet = false;
  bool dynamics = false;
};

int run_twin(const TwinCommandOptions& o) {
  const Scene scene = load_scene(o.scene);
  ClosedLoopOptions loop = o.loop;
  loop.twin.dynamics = drive_dynamics(scene.model, o.dynamics, "twin");
  if (!o.faults_file.empty()) loop.faults = read_faults(o.faults_file);
  const std::pair<Fault::Kind, const std::vector<std::string>*> flags[] = {
      {Fault::Kind::kStuck, &o.stuck},
      {Fault::Kind::kDisabled, &o.disable},
      {Fault::Kind::kSlow, &o.slow},
      {Fault::Kind::kDropped, &o.drop},
      {Fault::Kind::kDelayed, &o.delay}};
  for (const auto& [kind, texts] : flags)
    for (const std::string& text : *texts) loop.faults.push_back(parse_fault_flag(kind, text));
  PlannerParams params = o.params;
  params.async_guard = !o.sync_guard;
  const Problem problem = make_problem(scene, params);
  ClosedLoopResult r;
  {
    ProgressLine line("steps", static_cast<double>(max_move_steps(problem)), !o.quiet);
    if (line.shown())
      loop.progress = [&line](long step, long, int on_target) {
        line.update(static_cast<double>(step), std::to_string(on_target) + " on target");
      };
    r = run_closed_loop(problem, loop);
    loop.progress = nullptr;
  }
  if (r.interrupted) {
    std::printf("interrupted after step %d (drill): resume with --checkpoint %s --resume\n",
                r.steps, loop.checkpoint.c_str());
    return 0;
  }
  if (!o.out.empty()) write_trajectory(o.out, r.trajectory, scene.layout);
  if (!o.report.empty())
    write_file_atomically(
        o.report, [&](std::ostream& out) { out << closed_loop_report_json(problem, r, loop); });
  // The outputs hold the whole run now: the checkpoint has nothing left to resume.
  if (!loop.checkpoint.empty()) {
    std::remove((loop.checkpoint + ".journal").c_str());
    std::remove(loop.checkpoint.c_str());
  }
  if (!o.quiet) {
    if (r.resumed_at_step >= 0)
      std::printf("resumed at step %ld from %s\n", r.resumed_at_step, loop.checkpoint.c_str());
    std::printf("closed loop: %zu positioners, %d steps, makespan %.2f s (%s)\n", problem.size(),
                r.steps, r.makespan_s, r.stop_reason.c_str());
    std::printf("converged %d / %d targets; contacts %zu, near contacts %zu\n", r.converged,
                r.targets, r.contacts.size(), r.near_contacts.size());
    for (const auto& f : r.faults) {
      std::string what;
      if (f.known_at_start) what = "frozen as an obstacle, ";
      if (f.commands_dropped + f.commands_late + f.commands_delayed > 0)
        what += std::to_string(f.commands_dropped + f.commands_late) + " commands lost, " +
                std::to_string(f.commands_delayed) + " late, ";
      if (f.detected)
        what += "seen not to follow at " + std::to_string(f.detected_s) + " s and frozen (" +
                std::to_string(f.retries) + " retries), ";
      std::printf("  fault %s on %d: %s%s\n", fault_kind_name(f.fault.kind), f.fault.id,
                  what.c_str(), outcome_name(f.outcome));
    }
  }
  return r.contacts.empty() ? 0 : static_cast<int>(ExitCode::kCollision);
}

}  // namespace

void add_twin_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<TwinCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "twin", "run the planner in closed loop with the Bullet twin, with faults");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--out", o->out, "write the measured trajectory CSV");
  cmd->add_flag("--dynamics", o->dynamics,
                "drives with the model's response (acceleration limit, time constant); a "
                "resumed run's drives start from rest, as the hardware's would");
  cmd->add_option("--report", o->report, "write the result as JSON");
  cmd->add_option("--faults", o->faults_file, "faults JSON file");
  cmd->add_option("--stuck", o->stuck, "ID:JOINT:T, a joint (alpha/beta) stuck from T s");
  cmd->add_option("--disable", o->disable, "ID, a positioner frozen from the start");
  cmd->add_option("--slow", o->slow, "ID:FRACTION, motors at a fraction of the commanded speed");
  cmd->add_option("--drop", o->drop, "ID:PROBABILITY, each step's command lost with this chance");
  cmd->add_option("--delay", o->delay,
                  "ID:SECONDS, each command up to this late (past its step: discarded)");
  cmd->add_flag("--sync-guard", o->sync_guard,
                "guard the synchronous motion only (unsafe with lost or late commands)");
  add_planner_options(*cmd, o->params, kTwinFlag);
  cmd->add_option("--checkpoint", o->loop.checkpoint,
                  "write the run's state after every step (FILE and FILE.journal)");
  cmd->add_flag("--resume", o->loop.resume, "continue the run of --checkpoint after a kill");
  cmd->add_option("--interrupt-after", o->loop.interrupt_after_steps,
                  "drill: stop after this many steps, as a kill would")
      ->check(CLI::Range(0L, 1000000000L));
  cmd->add_option("--detect-steps", o->loop.detect_steps,
                  "steps in a row a joint must not follow to be frozen")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--retry", o->loop.retry_s,
                  "a frozen positioner is commanded again after this, doubling (s)")
      ->check(CLI::Range(0.01, 1e6))
      ->capture_default_str();
  cmd->add_option("--noise-deg", o->loop.noise_deg, "sigma of the noise on measured angles, deg")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--seed", o->loop.seed, "seed of the noise");
  cmd->add_option("--substeps", o->loop.substeps_per_step, "physics substeps per planner step")
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--quiet", o->quiet, "print nothing; the exit code says it");
  cmd->callback(guarded(exit_code, [o] { return run_twin(*o); }));
}

}  // namespace fibertwin::cli
