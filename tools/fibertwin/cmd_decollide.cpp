// `fibertwin decollide`: separate positioners whose start poses overlap, with the least motion.
#include <cstdio>
#include <filesystem>
#include <ostream>

#include "models/error.h"
#include "models/units.h"
#include "planner/decollide.h"
#include "planner/param_table.h"
#include "planner/report.h"
#include "scenes/atomic_file.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

struct DecollideOptions {
  SceneOptions scene;
  PlannerParams params;
  std::string out = "decollide.csv";
  std::string layout_out;
  std::string report;
  bool quiet = false;
};

int run_decollide(const DecollideOptions& o) {
  if (!o.layout_out.empty() && std::filesystem::path(o.layout_out) == std::filesystem::path(o.out))
    throw InputError("--layout-out: the layout would overwrite the move (" + o.out + ")",
                     ExitCode::kUsage);
  for (const std::string& path : {o.out, o.layout_out, o.report})
    if (!path.empty()) check_writable(path);
  const Scene scene = load_scene(o.scene);
  const DecollideResult r = decollide(scene, o.params);
  write_trajectory(o.out, r.trajectory, scene.layout);
  if (!o.layout_out.empty()) {
    Layout separated = scene.layout;
    for (size_t i = 0; i < r.end.size(); ++i) separated.positioners[i].start = r.end[i];
    write_layout(o.layout_out, separated);
  }
  if (!o.report.empty())
    write_file_atomically(o.report,
                          [&](std::ostream& out) { out << decollide_report_json(scene, r); });
  if (!o.quiet) {
    std::printf(
        "%s: %zu positioners, touching pairs at the start: %zu, %zu units moved in %.2f s\n",
        scene.name.c_str(), scene.arms.size(), r.touching.size(), r.moved.size(),
        r.trajectory.times.back());
    for (const auto& m : r.moved)
      std::printf("  positioner %d: alpha %+.1f deg, beta %+.1f deg\n", m.id, m.alpha_deg,
                  m.beta_deg);
    if (r.separated()) {
      std::printf("separated: every pair clear by %.3f mm\n", o.params.guard_clearance_mm);
    } else {
      std::printf("NOT SEPARATED: %zu pairs still touch\n", r.remaining.size());
      for (const auto& p : r.remaining)
        std::printf("  positioners %d and %d: overlap %.3f mm\n", p.id_a, p.id_b,
                    -p.final_clearance_mm);
    }
    std::printf("trajectory: %s\n", o.out.c_str());
    if (!o.layout_out.empty()) std::printf("layout with these poses: %s\n", o.layout_out.c_str());
    if (!o.report.empty()) std::printf("report: %s\n", o.report.c_str());
  }
  return r.separated() ? 0 : static_cast<int>(ExitCode::kCollision);
}

}  // namespace

void add_decollide_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<DecollideOptions>();
  CLI::App* cmd = app.add_subcommand(
      "decollide",
      "separate positioners whose start poses overlap (after a power cut or a manual move) with "
      "the least motion; plan from the poses it leaves (--layout-out)");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--out", o->out, "the separating move (trajectory CSV)")->capture_default_str();
  cmd->add_option("--layout-out", o->layout_out,
                  "the layout with the separated poses as start poses, to plan from");
  cmd->add_option("--report", o->report, "report JSON to write");
  cmd->add_flag("--quiet", o->quiet, "print nothing but errors");
  add_planner_options(*cmd, o->params, kDecollideFlag);
  cmd->callback(guarded(exit_code, [o] { return run_decollide(*o); }));
}

}  // namespace fibertwin::cli
