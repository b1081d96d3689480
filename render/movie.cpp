#include "render/movie.h"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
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

std::vector<std::string> write_contact_stills(const Scene& scene, const Trajectory& tr,
                                              const std::vector<Contact>& contacts,
                                              const ViewOptions& view, const std::string& dir,
                                              size_t max_stills) {
  if (tr.samples() == 0) throw InputError("the trajectory has no samples: nothing to render");
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir, 0, "cannot create the stills directory: " + ec.message());
  std::map<int, size_t> index;
  for (size_t i = 0; i < scene.layout.positioners.size(); ++i)
    index[scene.layout.positioners[i].id] = i;
  std::vector<std::string> written;
  const double window = contact_window(tr, 0);
  for (const Contact& c : contacts) {
    if (written.size() >= max_stills) break;
    // The pair's bases (ids the scene does not know are left out of the framing).
    Vec2 sum = Vec2::Zero();
    int known = 0;
    for (int id : c.ids)
      if (auto it = index.find(id); it != index.end()) sum += scene.arms[it->second].base, ++known;
    if (known == 0) continue;
    ViewOptions v = view;
    v.has_region = true;
    v.region_x_mm = sum.x() / known;
    v.region_y_mm = sum.y() / known;
    v.region_r_mm = 1.6 * std::max(scene.model.pitch_mm, scene.model.reach_mm());
    v.highlight = c.ids;
    Renderer renderer(scene, v);
    const double at = c.deepest_s >= 0 ? c.deepest_s : c.first_s;
    std::string name = "contact_";
    char number[16];
    std::snprintf(number, sizeof number, "%03zu", written.size() + 1);
    name += number;
    for (int id : c.ids) {  // in steps: GCC 12 warns falsely on "_" + to_string (-Wrestrict)
      name += '_';
      name += std::to_string(id);
    }
    // A layer name from a report becomes part of a file name: keep it to safe characters.
    if (!c.layer.empty()) {
      name += '_';
      for (char ch : c.layer) name += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '-';
    }
    name += ".png";
    const std::string path = (std::filesystem::path(dir) / name).string();
    write_png(path, renderer.render(snapshot_at(scene, tr, at, contacts, window)));
    written.push_back(path);
  }
  return written;
}

}  // namespace fibertwin::render
