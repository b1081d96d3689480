#include "render/internal/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fibertwin::render::internal {

namespace {

constexpr int kLeft = 64, kRight = 16, kTop = 32, kBottom = 48;

std::string num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", std::isfinite(v) ? v : 0.0);
  return text;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) for about `count` ticks over `span`.
double tick_step(double span, int count) {
  if (!(span > 0)) return 1;
  const double raw = span / count;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

struct Frame {
  double x0, x1, y0, y1;
  int w, h;
  double px(double x) const { return kLeft + (x - x0) / (x1 - x0) * (w - kLeft - kRight); }
  double py(double y) const { return h - kBottom - (y - y0) / (y1 - y0) * (h - kTop - kBottom); }
};

// The svg header, the axes with ticks and labels, and the title.
std::string axes(const Frame& f, const PlotStyle& s) {
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" + escape_html(s.id) +
                    "\" width=\"" + std::to_string(f.w) + "\" height=\"" + std::to_string(f.h) +
                    "\" viewBox=\"0 0 " + std::to_string(f.w) + " " + std::to_string(f.h) +
                    "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  out += "<rect width=\"100%\" height=\"100%\" fill=\"#fff\"/>\n";
  out += "<text x=\"" + std::to_string(f.w / 2) +
         "\" y=\"18\" text-anchor=\"middle\" font-size=\"14\">" + escape_html(s.title) +
         "</text>\n";
  const double xs = tick_step(f.x1 - f.x0, 8), ys = tick_step(f.y1 - f.y0, 6);
  for (double x = std::ceil(f.x0 / xs) * xs; x <= f.x1 + 1e-9 * xs; x += xs)
    out += "<line x1=\"" + num(f.px(x)) + "\" y1=\"" + num(f.py(f.y0)) + "\" x2=\"" + num(f.px(x)) +
           "\" y2=\"" + num(f.py(f.y1)) + "\" stroke=\"#eee\"/><text x=\"" + num(f.px(x)) +
           "\" y=\"" + num(f.py(f.y0) + 16) + "\" text-anchor=\"middle\">" +
           num(std::abs(x) < 1e-12 ? 0 : x) + "</text>\n";
  for (double y = std::ceil(f.y0 / ys) * ys; y <= f.y1 + 1e-9 * ys; y += ys)
    out += "<line x1=\"" + num(f.px(f.x0)) + "\" y1=\"" + num(f.py(y)) + "\" x2=\"" +
           num(f.px(f.x1)) + "\" y2=\"" + num(f.py(y)) + "\" stroke=\"#eee\"/><text x=\"" +
           num(f.px(f.x0) - 6) + "\" y=\"" + num(f.py(y) + 4) + "\" text-anchor=\"end\">" +
           num(std::abs(y) < 1e-12 ? 0 : y) + "</text>\n";
  out += "<rect x=\"" + num(f.px(f.x0)) + "\" y=\"" + num(f.py(f.y1)) + "\" width=\"" +
         num(f.px(f.x1) - f.px(f.x0)) + "\" height=\"" + num(f.py(f.y0) - f.py(f.y1)) +
         "\" fill=\"none\" stroke=\"#444\"/>\n";
  out += "<text x=\"" + num((f.px(f.x0) + f.px(f.x1)) / 2) + "\" y=\"" + std::to_string(f.h - 10) +
         "\" text-anchor=\"middle\">" + escape_html(s.x_label) + "</text>\n";
  out += "<text transform=\"translate(14," + num((f.py(f.y0) + f.py(f.y1)) / 2) +
         ") rotate(-90)\" text-anchor=\"middle\">" + escape_html(s.y_label) + "</text>\n";
  return out;
}

std::string legend(const Frame& f, const std::vector<Series>& series) {
  std::string out;
  double y = f.py(f.y1) + 16;
  for (const Series& s : series) {
    if (s.label.empty()) continue;
    const double x = f.px(f.x1) - 150;
    out += "<rect x=\"" + num(x) + "\" y=\"" + num(y - 9) +
           "\" width=\"12\" height=\"10\" fill=\"" + s.colour + "\"/><text x=\"" + num(x + 18) +
           "\" y=\"" + num(y) + "\">" + escape_html(s.label) + "</text>\n";
    y += 16;
  }
  return out;
}

}  // namespace

std::string escape_html(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string line_plot(const std::vector<Series>& series, const PlotStyle& style,
                      const std::vector<std::pair<double, std::string>>& vlines) {
  Frame f{0, 1, 0, 1, style.width, style.height};
  bool any = false;
  for (const Series& s : series)
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
      if (!any) f.x0 = f.x1 = s.x[k], f.y0 = f.y1 = s.y[k], any = true;
      f.x0 = std::min(f.x0, s.x[k]), f.x1 = std::max(f.x1, s.x[k]);
      f.y0 = std::min(f.y0, s.y[k]), f.y1 = std::max(f.y1, s.y[k]);
    }
  for (const auto& [x, label] : vlines)
    if (std::isfinite(x)) f.x1 = std::max(f.x1, x);
  f.x0 = std::min(f.x0, 0.0), f.y0 = std::min(f.y0, 0.0);
  if (f.x1 <= f.x0) f.x1 = f.x0 + 1;
  if (f.y1 <= f.y0) f.y1 = f.y0 + 1;
  f.y1 += 0.05 * (f.y1 - f.y0);
  std::string out = axes(f, style);
  for (const auto& [x, label] : vlines) {
    if (!std::isfinite(x)) continue;
    out += "<line x1=\"" + num(f.px(x)) + "\" y1=\"" + num(f.py(f.y0)) + "\" x2=\"" + num(f.px(x)) +
           "\" y2=\"" + num(f.py(f.y1)) + "\" stroke=\"#888\" stroke-dasharray=\"4 3\"/>";
    // Labels of markers near the right edge go to the left of the line, inside the plot.
    const bool right = (x - f.x0) > 0.8 * (f.x1 - f.x0);
    out += "<text x=\"" + num(f.px(x) + (right ? -4 : 4)) + "\" y=\"" +
           num(f.py(f.y1) + (right ? 28 : 14)) + "\" fill=\"#666\" text-anchor=\"" +
           (right ? "end" : "start") + "\">" + escape_html(label) + "</text>\n";
  }
  for (const Series& s : series) {
    out += "<polyline fill=\"none\" stroke-width=\"2\" stroke=\"" + s.colour + "\" points=\"";
    for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k)
      if (std::isfinite(s.x[k]) && std::isfinite(s.y[k]))
        out += num(f.px(s.x[k])) + "," + num(f.py(s.y[k])) + " ";
    out += "\"/>\n";
  }
  return out + legend(f, series) + "</svg>\n";
}

std::string histogram(const std::vector<Series>& series, int bins, const PlotStyle& style) {
  bins = std::max(bins, 1);
  double lo = 0, hi = 0;
  bool any = false;
  for (const Series& s : series)
    for (double v : s.x) {
      if (!std::isfinite(v)) continue;
      if (!any) lo = hi = v, any = true;
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
  if (hi <= lo) hi = lo + 1;
  const double width = (hi - lo) / bins;
  std::vector<std::vector<int>> counts(series.size(),
                                       std::vector<int>(static_cast<size_t>(bins), 0));
  int top = 1;
  for (size_t k = 0; k < series.size(); ++k)
    for (double v : series[k].x) {
      if (!std::isfinite(v)) continue;
      const int b = std::clamp(static_cast<int>((v - lo) / width), 0, bins - 1);
      top = std::max(top, ++counts[k][static_cast<size_t>(b)]);
    }
  Frame f{lo, hi, 0, top * 1.08, style.width, style.height};
  std::string out = axes(f, style);
  // Series side by side within each bin.
  const double slot = width / static_cast<double>(std::max<size_t>(series.size(), 1));
  for (size_t k = 0; k < series.size(); ++k)
    for (int b = 0; b < bins; ++b) {
      const int c = counts[k][static_cast<size_t>(b)];
      if (!c) continue;
      const double x0 = lo + b * width + static_cast<double>(k) * slot;
      out += "<rect x=\"" + num(f.px(x0)) + "\" y=\"" + num(f.py(c)) + "\" width=\"" +
             num(std::max(1.0, f.px(x0 + slot) - f.px(x0) - 0.5)) + "\" height=\"" +
             num(f.py(0) - f.py(c)) + "\" fill=\"" + series[k].colour + "\"><title>" + num(c) +
             "</title></rect>\n";
    }
  return out + legend(f, series) + "</svg>\n";
}

}  // namespace fibertwin::render::internal
