// `fibertwin validate`: replays a trajectory in the Bullet twin and reports rigid-body contacts.
#include <cstdio>
#include <memory>
#include <numbers>

#include "models/error.h"
#include "models/units.h"
#include "scenes/atomic_file.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/progress.h"
#include "tools/fibertwin/scene_options.h"
#include "twin/report.h"
#include "twin/twin.h"

namespace fibertwin::cli {

namespace {

struct ValidateOptions {
  SceneOptions scene;
  std::string traj, report;
  TwinOptions twin;
  bool quiet = false;
};

int run_validate(const ValidateOptions& o) {
  const Scene scene = load_scene(o.scene);
  const Trajectory tr = read_trajectory(o.traj, scene.layout);
  ReplayResult r;
  {
    ProgressLine line("s of move replayed", tr.times.back() - tr.times.front(), !o.quiet);
    TwinOptions twin = o.twin;
    if (line.shown()) twin.progress = [&line](double t, double) { line.update(t); };
    r = replay(scene, tr, twin);
  }
  if (!o.report.empty())
    write_file_atomically(o.report,
                          [&](std::ostream& out) { out << replay_report_json(scene, r, o.twin); });
  if (!o.quiet) {
    std::printf("%s: %zu positioners, %.2f s simulated in %d substeps\n", o.traj.c_str(),
                scene.arms.size(), r.simulated_s, r.substeps);
    std::printf("max tracking error %.6f deg\n", r.max_tracking_error_rad * kDegPerRad);
    std::printf("contacts: %zu, near contacts (< %.3f mm): %zu\n", r.contacts.size(),
                o.twin.near_margin_mm, r.near_contacts.size());
    for (const auto& c : r.contacts)
      std::printf("  positioners %d and %d, layer %s, from t = %.3f s, depth %.4f mm\n", c.id_a,
                  c.id_b, scene.model.layers[c.layer].name.c_str(), c.first_s,
                  -c.deepest.distance_mm);
    for (const FollowFault& f : r.follow_faults) {
      if (f.joint == "fiber")
        std::printf(
            "  not followed: positioner %d's fiber ends %.4f mm from the trajectory's "
            "(limit %.4f mm)\n",
            f.id, f.value, f.limit);
      else
        std::printf("  not followed: positioner %d %s %s at t = %.3f s: %.6g (limit %.6g %s)\n",
                    f.id, f.joint.c_str(), f.what.c_str(), f.t_s, f.value, f.limit,
                    f.what == "speed" ? "deg/s" : "deg");
    }
    std::printf("%s\n", !r.contacts.empty() ? "CONTACT"
                        : !r.followed() ? "NOT FOLLOWED: the twin could not follow the trajectory"
                                        : "clean: no contact");
  }
  return r.clean() ? 0 : static_cast<int>(ExitCode::kCollision);
}

}  // namespace

void add_validate_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ValidateOptions>();
  CLI::App* cmd =
      app.add_subcommand("validate",
                         "replay a trajectory in the Bullet twin (velocity-driven motors) "
                         "and report rigid-body contacts");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--traj", o->traj, "trajectory CSV to replay")->required();
  cmd->add_option("--report", o->report, "write the result as JSON");
  cmd->add_option("--near-margin", o->twin.near_margin_mm,
                  "report pairs closer than this (mm) as near contacts")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--substep", o->twin.substep_s, "physics substep, s")
      ->check(CLI::Range(1e-5, 1.0));
  cmd->add_flag("--quiet", o->quiet, "print nothing; the exit code says it");
  cmd->callback(guarded(exit_code, [o] { return run_validate(*o); }));
}

}  // namespace fibertwin::cli
