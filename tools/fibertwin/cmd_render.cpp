// `fibertwin render`: frames, video and a still of a trajectory, offscreen (no display).
#include <cstdio>
#include <iostream>
#include <sstream>

#include "models/error.h"
#include "render/movie.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/progress.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

struct RenderCommandOptions {
  SceneOptions scene;
  std::string traj, png_dir, mp4, still, contacts, size = "1280x720", view = "top", region,
                                                   highlight, contact_stills;
  int max_stills = 50;
  double fps = 0, video_fps = 25;
  int supersample = 2, msaa = 1;
  bool quiet = false;
  bool bodies = false;
};

// "WxH" -> width, height.
void parse_size(const std::string& text, int& w, int& h) {
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || !in.eof())
    throw InputError("--size: expected WxH, e.g. 1280x720, got '" + text + "'", ExitCode::kUsage);
}

std::vector<double> parse_numbers(const std::string& text, const char* option) {
  std::vector<double> out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      out.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(std::string(option) + ": '" + item + "' is not a number", ExitCode::kUsage);
    }
  }
  return out;
}

int run_render(const RenderCommandOptions& o) {
  if (o.png_dir.empty() && o.mp4.empty() && o.still.empty() && o.contact_stills.empty())
    throw InputError(
        "nothing to write: give --png DIR, --mp4 FILE, --still FILE or --contact-stills DIR",
        ExitCode::kUsage);
  if (!o.contact_stills.empty() && o.contacts.empty())
    throw InputError("--contact-stills needs --contacts REPORT (the twin's contacts)",
                     ExitCode::kUsage);
  const Scene scene = load_scene(o.scene);
  const Trajectory tr = read_trajectory(o.traj, scene.layout);
  render::MovieOptions m;
  parse_size(o.size, m.view.width, m.view.height);
  m.view.kind = render::parse_view(o.view);
  m.view.supersample = o.supersample;
  m.view.msaa = o.msaa;
  m.view.bodies = o.bodies;
  if (!o.region.empty()) {
    const std::vector<double> r = parse_numbers(o.region, "--region");
    if (r.size() != 3)
      throw InputError("--region: expected x,y,r in mm, got '" + o.region + "'", ExitCode::kUsage);
    m.view.has_region = true;
    m.view.region_x_mm = r[0], m.view.region_y_mm = r[1], m.view.region_r_mm = r[2];
  }
  if (!o.highlight.empty())
    for (double id : parse_numbers(o.highlight, "--highlight"))
      m.view.highlight.push_back(static_cast<int>(id));
  m.fps = o.fps;
  m.video_fps = o.video_fps;
  if (!o.contacts.empty()) m.contacts = render::read_contacts(o.contacts);
  m.png_dir = o.png_dir;
  m.mp4 = o.mp4;
  m.still = o.still;
  if (!o.contact_stills.empty()) {
    const std::vector<std::string> files = render::write_contact_stills(
        scene, tr, m.contacts, m.view, o.contact_stills, static_cast<size_t>(o.max_stills));
    if (!o.quiet)
      std::printf("contact stills: %zu of %zu contacts in %s\n", files.size(), m.contacts.size(),
                  o.contact_stills.c_str());
    if (o.png_dir.empty() && o.mp4.empty() && o.still.empty()) return 0;
  }
  render::MovieStats s;
  {
    ProgressLine line("frames", 0, !o.quiet);
    if (line.shown())
      m.progress = [&line](size_t done, size_t frames) {
        line.update(double(done), "", double(frames));
      };
    s = render::render_movie(scene, tr, m);
  }
  if (!o.quiet) {
    std::printf("rendered %zu frames of %dx%d (%s view) in %.2f s: %.1f frames/s\n", s.frames,
                m.view.width, m.view.height, o.view.c_str(), s.render_seconds,
                s.render_seconds > 0 ? static_cast<double>(s.frames) / s.render_seconds : 0.0);
    if (!o.png_dir.empty()) std::printf("frames: %s\n", o.png_dir.c_str());
    if (!o.mp4.empty()) std::printf("video: %s (%s)\n", o.mp4.c_str(), s.codec.c_str());
    if (!o.still.empty()) std::printf("still: %s\n", o.still.c_str());
  }
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<RenderCommandOptions>();
  CLI::App* cmd =
      app.add_subcommand("render", "render a trajectory offscreen: PNG frames, MP4 video, a still");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--traj", o->traj, "trajectory CSV to render")->required();
  cmd->add_option("--png", o->png_dir, "write frame_NNNNN.png into this directory");
  cmd->add_option("--mp4", o->mp4, "write an MP4 video (H.264, yuv420p)");
  cmd->add_option("--still", o->still, "write a PNG of the final state");
  cmd->add_option("--size", o->size, "frame size WxH (even for video)")->capture_default_str();
  cmd->add_option("--fps", o->fps, "frames per second of move time; 0 = one frame per sample")
      ->check(CLI::Range(0.0, 240.0))
      ->capture_default_str();
  cmd->add_option("--video-fps", o->video_fps, "playback rate of the MP4 when --fps is 0")
      ->check(CLI::Range(1.0, 240.0))
      ->capture_default_str();
  cmd->add_option("--view", o->view, "top or perspective")->capture_default_str();
  cmd->add_option("--region", o->region,
                  "draw only the disc x,y,r (mm) instead of the whole focal plane");
  cmd->add_option("--highlight", o->highlight, "positioner ids to ring, comma separated");
  cmd->add_option("--contacts", o->contacts, "twin report JSON whose contacts are coloured");
  cmd->add_option("--contact-stills", o->contact_stills,
                  "write one PNG per contact of --contacts into this directory: the pair zoomed "
                  "and ringed at its deepest instant");
  cmd->add_option("--max-stills", o->max_stills, "at most this many contact stills")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--supersample", o->supersample, "anti-aliasing factor (1 = none)")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  cmd->add_option("--msaa", o->msaa, "multisample anti-aliasing samples (1 = none)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  cmd->add_flag("--bodies", o->bodies,
                "perspective view: draw the arms as the model's 3-D bodies (what validate "
                "--bodies collides) instead of the envelope's capsules");
  cmd->add_flag("--quiet", o->quiet, "print nothing but errors");
  cmd->callback(guarded(exit_code, [o] { return run_render(*o); }));
}

}  // namespace fibertwin::cli
