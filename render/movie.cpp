#include "render/movie.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "models/error.h"
#include "render/video.h"

namespace fibertwin::render {

double contact_window(const Trajectory& tr, double fps) {
  if (fps > 0) return 0.5 / fps;
  if (tr.samples() < 2) return 0;
  return 0.5 * (tr.times.back() - tr.times.front()) / static_cast<double>(tr.samples() - 1);
}

MovieStats render_movie(const Scene& scene, const Trajectory& tr, const MovieOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  MovieStats stats;
  if (tr.samples() == 0) throw InputError("the trajectory has no samples: nothing to render");
  Renderer renderer(scene, o.view);
  const double window = contact_window(tr, o.fps);
  if (!o.png_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.png_dir, ec);
    if (ec) throw InputError(o.png_dir, 0, "cannot create the frame directory: " + ec.message());
  }
  const bool frames_wanted = !o.png_dir.empty() || !o.mp4.empty();
  std::optional<VideoWriter> video;
  if (!o.mp4.empty()) {
    video.emplace(o.mp4, o.view.width, o.view.height, o.fps > 0 ? o.fps : o.video_fps);
    stats.codec = video->codec_name();
  }
  if (frames_wanted) {
    const std::vector<double> times = frame_times(tr, o.fps);
    for (size_t f = 0; f < times.size(); ++f) {
      const Image image = renderer.render(snapshot_at(scene, tr, times[f], o.contacts, window));
      if (!o.png_dir.empty()) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%05zu.png", f);
        write_png((std::filesystem::path(o.png_dir) / name).string(), image);
      }
      if (video) video->add(image);
      ++stats.frames;
      if (o.progress) o.progress(stats.frames, times.size());
    }
    if (video) video->finish();
  }
  if (!o.still.empty())
    write_png(o.still,
              renderer.render(snapshot_at(scene, tr, tr.times.back(), o.contacts, window)));
  stats.render_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace fibertwin::render
