#include "render/report.h"

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "models/envelope.h"
#include "models/error.h"
#include "models/input_file.h"
#include "models/json_integer.h"
#include "render/internal/plots.h"
#include "render/movie.h"
#include "render/renderer.h"
#include "scenes/neighbours.h"

namespace fibertwin::render {

namespace {

using internal::escape_html;
using nlohmann::ordered_json;

std::string read_file(const std::string& path, const char* what, bool binary = false) {
  if (!std::filesystem::exists(path))
    throw InputError(path, 0, std::string("cannot open the ") + what + " (does it exist?)");
  return binary ? read_input_bytes(path) : read_input_file(path);
}

ordered_json read_json(const std::string& path, const char* what) {
  ordered_json j = ordered_json::parse(read_file(path, what), nullptr, false);
  if (j.is_discarded() || !j.is_object())
    throw InputError(path, 0, std::string("not a JSON object: the ") + what);
  return j;
}

std::string scalar_text(const ordered_json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", v.get<double>());
    return text;
  }
  return v.dump();
}

// Top-level scalars of the plan report in file order, and each object of scalars flattened
// (min_clearance_mm.upper, ...): the table follows whatever the planner writes.
std::string summary_table(const Scene& scene, const ordered_json& plan,
                          const std::vector<Contact>* contacts) {
  std::string rows;
  if (!plan.contains("scene"))
    rows = "<tr><th>scene</th><td>" + escape_html(scene.name) + "</td></tr>\n";
  for (const auto& [key, v] : plan.items()) {
    if (v.is_primitive() && !v.is_null()) {
      rows += "<tr><th>" + escape_html(key) + "</th><td>" + escape_html(scalar_text(v)) +
              "</td></tr>\n";
    } else if (v.is_object()) {
      for (const auto& [sub, w] : v.items())
        if (w.is_primitive())
          rows += "<tr><th>" + escape_html(key + "." + sub) + "</th><td>" +
                  escape_html(scalar_text(w)) + "</td></tr>\n";
    } else if (v.is_array() && (key == "deadlocked" || key == "infeasible" ||
                                key == "unreachable" || key == "unconverged_ids")) {
      rows += "<tr><th>" + escape_html(key) + " (count)</th><td>" + std::to_string(v.size()) +
              "</td></tr>\n";
    }
  }
  if (contacts)
    rows += "<tr><th>twin contacts</th><td>" + std::to_string(contacts->size()) + "</td></tr>\n";
  return "<table class=\"summary\">\n" + rows + "</table>\n";
}

// Converged count against time: the plan report's curve, else computed from the trajectory.
internal::Series converged_curve(const Scene& scene, const Trajectory& tr,
                                 const ordered_json& plan) {
  internal::Series s{"converged", "#2a8", {}, {}};
  if (auto it = plan.find("converged_vs_time"); it != plan.end() && it->is_array()) {
    for (const auto& p : *it)
      if (p.is_array() && p.size() >= 2 && p[0].is_number() && p[1].is_number()) {
        s.x.push_back(p[0].get<double>());
        s.y.push_back(p[1].get<double>());
      }
  }
  if (s.x.empty())
    for (size_t k = 0; k < tr.samples(); ++k) {
      s.x.push_back(tr.times[k]);
      s.y.push_back(snapshot_at(scene, tr, tr.times[k]).converged);
    }
  return s;
}

// Clearance of every neighbour pair in the final poses, per layer.
std::vector<internal::Series> final_clearances(const Scene& scene, const Trajectory& tr) {
  const char* colours[] = {"#36c", "#e83", "#6a3", "#a4c"};
  std::vector<internal::Series> out;
  const size_t last = tr.samples() - 1;
  const auto pairs = neighbour_pairs(scene.arms, scene.model);
  for (size_t l = 0; l < scene.model.layers.size(); ++l) {
    const EnvelopeLayer& layer = scene.model.layers[l];
    internal::Series s{"layer " + layer.name, colours[l % 4], {}, {}};
    for (const auto& [i, j] : pairs) {
      const auto a = static_cast<size_t>(i), b = static_cast<size_t>(j);
      s.x.push_back(capsule_clearance(layer_capsule(scene.arms[a], layer, tr.pose(last, a)),
                                      layer_capsule(scene.arms[b], layer, tr.pose(last, b))));
    }
    out.push_back(std::move(s));
  }
  return out;
}

struct Deadlocked {
  int id;
  double error_mm;
  std::string kind;           ///< from the plan report's diagnosis, if any
  std::vector<int> blockers;  ///< the neighbours in its way
};

std::vector<Deadlocked> deadlocked_list(const Scene& scene, const Trajectory& tr,
                                        const ordered_json& plan) {
  std::vector<Deadlocked> out;
  if (auto it = plan.find("deadlocked"); it != plan.end() && it->is_array()) {
    for (const auto& d : *it) {
      if (d.is_number_integer())
        out.push_back({json_integer<int>(d, "plan report: deadlocked"), -1, {}, {}});
      else if (d.is_object() && d.contains("id") && d["id"].is_number_integer()) {
        Deadlocked entry{
            json_integer<int>(d["id"], "plan report: deadlocked id"),
            d.contains("error_mm") && d["error_mm"].is_number() ? d["error_mm"].get<double>() : -1,
            {},
            {}};
        if (d.contains("kind") && d["kind"].is_string()) entry.kind = d["kind"].get<std::string>();
        if (d.contains("blockers") && d["blockers"].is_array())
          for (const auto& b : d["blockers"])
            if (b.is_number_integer())
              entry.blockers.push_back(json_integer<int>(b, "plan report: blocker id"));
        out.push_back(std::move(entry));
      }
    }
    return out;
  }
  // No list in the report: the final snapshot's deadlocked positioners.
  const Snapshot s = snapshot_at(scene, tr, tr.times.back());
  for (size_t i = 0; i < s.status.size(); ++i)
    if (s.status[i] == Status::kDeadlocked) {
      const Target& t = scene.targets.targets[static_cast<size_t>(scene.target_of[i])];
      out.push_back({scene.layout.positioners[i].id,
                     (fiber_position(scene.arms[i], s.poses[i]) - t.position).norm(),
                     {},
                     {}});
    }
  return out;
}

constexpr const char* kStyle =
    R"(body{font-family:sans-serif;margin:24px;color:#222;max-width:1100px}
h1{font-size:22px}h2{font-size:18px;margin-top:28px}
table.summary{border-collapse:collapse}table.summary th,table.summary td{border:1px solid #ccc;padding:3px 8px;
text-align:left;font-size:13px}table.summary th{background:#f4f4f4;font-weight:normal}
.stills{display:flex;flex-wrap:wrap;gap:12px}.stills figure{margin:0;font-size:12px}
.stills img{display:block;border:1px solid #ccc}video{max-width:100%;background:#000}
)";

}  // namespace

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t k = 0;
  for (; k + 2 < bytes.size(); k += 3) {
    const uint32_t v = static_cast<uint32_t>(static_cast<uint8_t>(bytes[k])) << 16 |
                       static_cast<uint32_t>(static_cast<uint8_t>(bytes[k + 1])) << 8 |
                       static_cast<uint8_t>(bytes[k + 2]);
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], table[v & 63]};
  }
  if (k + 1 == bytes.size()) {
    const uint32_t v = static_cast<uint32_t>(static_cast<uint8_t>(bytes[k])) << 16;
    out += {table[v >> 18], table[(v >> 12) & 63], '=', '='};
  } else if (k + 2 == bytes.size()) {
    const uint32_t v = static_cast<uint32_t>(static_cast<uint8_t>(bytes[k])) << 16 |
                       static_cast<uint32_t>(static_cast<uint8_t>(bytes[k + 1])) << 8;
    out += {table[v >> 18], table[(v >> 12) & 63], table[(v >> 6) & 63], '='};
  }
  return out;
}

std::string html_report(const Scene& scene, const Trajectory& tr, const ReportOptions& o) {
  if (tr.samples() == 0) throw InputError("the trajectory has no samples: nothing to report");
  const ordered_json plan = read_json(o.plan_report, "plan report");
  std::vector<Contact> contacts;
  if (!o.twin_report.empty()) contacts = read_contacts(o.twin_report);
  const std::string title = "fibertwin run report: " + scene.name;

  std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
      escape_html(title) + "</title>\n<style>" + kStyle + "</style>\n</head>\n<body>\n";
  html += "<h1>" + escape_html(title) + "</h1>\n";
  html += "<h2>Summary</h2>\n" +
          summary_table(scene, plan, o.twin_report.empty() ? nullptr : &contacts);

  // Fig. 4: converged positioners against time, with the physical lower bound marked.
  std::vector<std::pair<double, std::string>> marks;
  if (auto it = plan.find("lower_bound_s"); it != plan.end() && it->is_number())
    marks.push_back({it->get<double>(), "lower bound"});
  if (auto it = plan.find("makespan_s"); it != plan.end() && it->is_number())
    marks.push_back({it->get<double>(), "makespan"});
  internal::PlotStyle fig4{720,
                           360,
                           "Positioners converged against time",
                           "time (s)",
                           "converged positioners",
                           "converged-vs-time"};
  html += "<h2>Convergence</h2>\n" +
          internal::line_plot({converged_curve(scene, tr, plan)}, fig4, marks);

  internal::PlotStyle hist{720,
                           320,
                           "Final clearance between neighbours",
                           "clearance (mm)",
                           "neighbour pairs",
                           "clearance-histogram"};
  html +=
      "<h2>Final clearances</h2>\n" + internal::histogram(final_clearances(scene, tr), 40, hist);

  // Deadlocked positioners, each with its neighbourhood at the final state.
  const std::vector<Deadlocked> dead = deadlocked_list(scene, tr, plan);
  html += "<h2>Deadlocked positioners (" + std::to_string(dead.size()) + ")</h2>\n";
  if (dead.empty()) html += "<p>None.</p>\n";
  std::map<int, size_t> index_of;
  for (size_t i = 0; i < scene.layout.positioners.size(); ++i)
    index_of[scene.layout.positioners[i].id] = i;
  const double window = contact_window(tr, 0);
  const Snapshot final_state = snapshot_at(scene, tr, tr.times.back(), contacts, window);
  html += "<div class=\"stills\">\n";
  int stills = 0;
  for (const Deadlocked& d : dead) {
    char head[96];
    if (d.error_mm >= 0)
      std::snprintf(head, sizeof head, "positioner %d, %.3f mm from its target", d.id, d.error_mm);
    else
      std::snprintf(head, sizeof head, "positioner %d", d.id);
    std::string caption = head;
    if (!d.kind.empty()) caption.append(": ").append(d.kind);
    if (!d.blockers.empty()) {
      caption.append(", held by");
      for (int b : d.blockers) caption.append(" ").append(std::to_string(b));
    }
    auto it = index_of.find(d.id);
    if (it == index_of.end() || stills >= o.max_stills) {
      html += "<figure><figcaption>" + escape_html(caption) + "</figcaption></figure>\n";
      continue;
    }
    ViewOptions v;
    v.width = v.height = o.still_size;
    v.has_region = true;
    v.region_x_mm = scene.arms[it->second].base.x();
    v.region_y_mm = scene.arms[it->second].base.y();
    v.region_r_mm = 1.6 * std::max(scene.model.pitch_mm, scene.model.reach_mm());
    v.highlight = {d.id};
    v.highlight.insert(v.highlight.end(), d.blockers.begin(), d.blockers.end());
    v.overlay = false;
    Renderer renderer(scene, v);
    const std::string png = encode_png(renderer.render(final_state));
    html += "<figure><img alt=\"neighbourhood of positioner " + std::to_string(d.id) +
            "\" width=\"" + std::to_string(o.still_size) + "\" height=\"" +
            std::to_string(o.still_size) + "\" src=\"data:image/png;base64," + base64(png) +
            "\"><figcaption>" + escape_html(caption) + "</figcaption></figure>\n";
    ++stills;
  }
  html += "</div>\n";

  // The video: the given file, or one rendered now into a temporary file.
  std::string video_bytes;
  if (!o.video.empty()) {
    video_bytes = read_file(o.video, "video", true);
  } else {
    MovieOptions m;
    m.view.width = o.video_width;
    m.view.height = o.video_height;
    m.fps = o.video_fps;
    m.contacts = contacts;
    const auto tmp = std::filesystem::temp_directory_path() /
                     ("fibertwin-report-" + std::to_string(getpid()) + ".mp4");
    m.mp4 = tmp.string();
    try {
      render_movie(scene, tr, m);
      video_bytes = read_file(m.mp4, "rendered video", true);
    } catch (...) {
      std::filesystem::remove(tmp);
      throw;
    }
    std::filesystem::remove(tmp);
  }
  html +=
      "<h2>The move</h2>\n<video id=\"move\" controls muted loop playsinline "
      "src=\"data:video/mp4;base64," +
      base64(video_bytes) + "\"></video>\n";
  // Records whether the browser could decode the video (read by the headless test).
  html +=
      "<script>(function(){var v=document.getElementById('move');"
      "v.addEventListener('loadeddata',function(){document.body.setAttribute('data-video','loaded')"
      ";});"
      "v.addEventListener('error',function(){document.body.setAttribute('data-video','error');});})"
      "();"
      "</script>\n";
  html +=
      "<p style=\"font-size:12px;color:#666\">Colours: blue moving, green converged, orange "
      "stalled, red "
      "deadlocked, magenta in contact (twin), grey no target; yellow dots are targets, white dots "
      "fibers.</p>\n";
  html += "</body>\n</html>\n";
  return html;
}

}  // namespace fibertwin::render
