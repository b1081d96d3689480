#include <cstdio>
#include <iostream>
#include <numbers>

#include "models/drive.h"
#include "models/error.h"
#include "models/units.h"
#include "planner/report.h"
#include "scenes/atomic_file.h"
#include "scenes/waveform.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

struct CheckOptions {
  SceneOptions scene;
  std::string traj;
  std::string report;
  int threads = 1;
  bool any_timing = false;
  bool to_datum = false;
  bool separating = false;
  bool motor = false;
  bool quiet = false;
};

int run_check(const CheckOptions& o) {
  const Scene scene = load_scene(o.scene);
  const Trajectory tr = read_trajectory(o.traj, scene.layout);
  const CheckResult r =
      check_trajectory(scene, tr, o.threads, o.any_timing,
                       o.to_datum ? CheckGoal::kDatum : CheckGoal::kTargets, o.separating);
  // The motor rules: the trajectory read as the driver's waveform, every segment checked.
  std::vector<WaveformViolation> motor;
  if (o.motor) {
    segment_rules(scene.model, "check --motor");
    const WaveformConversion c = waveform_from_trajectory(scene, tr);
    motor = c.violations.empty() ? waveform_violations(scene.model, c.waveform) : c.violations;
  }
  const bool ok = r.ok() && motor.empty();
  if (!o.report.empty())
    write_file_atomically(o.report, [&](std::ostream& out) {
      out << check_report_json(scene, r, o.motor ? &motor : nullptr);
    });
  if (!o.quiet) {
    std::printf("%s: %zu positioners, %zu samples, makespan %.2f s\n", o.traj.c_str(),
                scene.arms.size(), tr.samples(), r.makespan_s);
    if (o.to_datum)
      std::printf("at the datum %d / %zu positioners\n", r.at_datum, scene.arms.size());
    else
      std::printf("converged %d / %d targets\n", r.converged, r.targets);
    std::printf("min swept clearance:");
    for (size_t l = 0; l < r.layer_names.size(); ++l)
      std::printf(" %s %.4f mm", r.layer_names[l].c_str(), r.min_clearance_mm[l]);
    std::printf("\ncollisions: %zu\n", r.collisions.size());
    for (const auto& c : r.collisions)
      std::printf("  positioners %d and %d, layer %s, t = %.3f s, overlap %.4f mm\n", c.id_a,
                  c.id_b, c.layer.c_str(), c.t_s, -c.clearance_mm);
    if (o.any_timing) {
      std::printf("steps not apart for every timing: %zu\n", r.timing_collisions.size());
      for (const auto& c : r.timing_collisions)
        std::printf(
            "  positioners %d and %d, layer %s, from t = %.3f s (skewed clearance %.4f mm)\n",
            c.id_a, c.id_b, c.layer.c_str(), c.t_s, c.clearance_mm);
    }
    std::printf("violations: %zu\n", r.violations.size());
    size_t shown = 0;
    for (const auto& v : r.violations) {
      if (++shown > 50) {
        std::printf("  ... %zu more\n", r.violations.size() - 50);
        break;
      }
      std::printf("  positioner %d: %s at t = %.3f s (%.6f, limit %.6f deg or deg/s)\n", v.id,
                  v.what.c_str(), v.t_s, v.value * kDegPerRad, v.limit * kDegPerRad);
    }
    if (o.motor) {
      std::printf("motor rules (%s): %zu violations\n", scene.model.drive->name.c_str(),
                  motor.size());
      for (size_t k = 0; k < motor.size() && k < 50; ++k)
        std::printf("  %s\n", motor[k].message().c_str());
      if (motor.size() > 50) std::printf("  ... %zu more\n", motor.size() - 50);
    }
    std::printf("%s\n", ok ? "OK: no collision, no violation" : "FAILED");
  }
  return ok ? 0 : static_cast<int>(ExitCode::kCollision);
}

}  // namespace

void add_check_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<CheckOptions>();
  CLI::App* cmd =
      app.add_subcommand("check",
                         "re-verify a trajectory: collisions (swept reference envelope), "
                         "convergence, speeds and ranges");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--traj", o->traj, "trajectory CSV to check")->required();
  cmd->add_option("--report", o->report, "write the result as JSON");
  add_threads_option(*cmd, o->threads, "worker threads");
  cmd->add_flag("--any-timing", o->any_timing,
                "also prove every step clear for any timing of each pair's two moves "
                "(what plan --async-guard promises)");
  cmd->add_flag("--to-datum", o->to_datum,
                "check a way back (plan --to-datum): it may start anywhere in range and every "
                "positioner must end at its datum, the scene's start pose");
  cmd->add_flag("--separating", o->separating,
                "check a separating move (fibertwin decollide): a pair touching at the start may "
                "only come apart, and must be apart at the end");
  cmd->add_flag("--motor", o->motor,
                "also check the model's motor rules (its \"drive\" rule set: whole steps per "
                "segment, least speed, speed change, a stop before reversing; plan --drive)");
  cmd->add_flag("--quiet", o->quiet, "print nothing; the exit code says it");
  cmd->callback(guarded(exit_code, [o] { return run_check(*o); }));
}

}  // namespace fibertwin::cli
