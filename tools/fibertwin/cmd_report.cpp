// `fibertwin report`: one self-contained HTML page for a run (plots, stills, the video).
#include <cstdio>
#include <iostream>

#include "models/error.h"
#include "render/report.h"
#include "scenes/atomic_file.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

struct ReportCommandOptions {
  SceneOptions scene;
  std::string traj, out;
  render::ReportOptions report;
  std::string video_size = "960x540";
  bool quiet = false;
};

int run_report(ReportCommandOptions o) {
  char x = 0;
  if (std::sscanf(o.video_size.c_str(), "%dx%d%c", &o.report.video_width, &o.report.video_height,
                  &x) != 2)
    throw InputError("--video-size: expected WxH, e.g. 960x540, got '" + o.video_size + "'",
                     ExitCode::kUsage);
  const Scene scene = load_scene(o.scene);
  const Trajectory tr = read_trajectory(o.traj, scene.layout);
  const std::string html = render::html_report(scene, tr, o.report);
  write_file_atomically(o.out, [&](std::ostream& out) { out << html; });
  if (!o.quiet)
    std::printf("report: %s (%.1f MB)\n", o.out.c_str(), static_cast<double>(html.size()) / 1e6);
  return 0;
}

}  // namespace

void add_report_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ReportCommandOptions>();
  CLI::App* cmd = app.add_subcommand("report", "write a self-contained HTML report of a run");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--traj", o->traj, "trajectory CSV")->required();
  cmd->add_option("--plan-report", o->report.plan_report,
                  "report JSON of `fibertwin plan --report`")
      ->required();
  cmd->add_option("--twin-report", o->report.twin_report, "twin report JSON (contacts)");
  cmd->add_option("--video", o->report.video, "MP4 to embed; default: render one");
  cmd->add_option("--video-size", o->video_size, "size of the rendered video, WxH")
      ->capture_default_str();
  cmd->add_option("--video-fps", o->report.video_fps,
                  "frames per second of move time; 0 = one per sample")
      ->check(CLI::Range(0.0, 240.0));
  cmd->add_option("--out", o->out, "HTML file to write")->required();
  cmd->add_flag("--quiet", o->quiet, "print nothing but errors");
  cmd->callback(guarded(exit_code, [o] { return run_report(*o); }));
}

}  // namespace fibertwin::cli
