// SVG plots made by the project: a line plot and a histogram, as self-contained <svg> strings
// for the HTML report. Internal to render/.
#pragma once

// Private to render/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_RENDER
#error "render/internal/ is private to render/ and its tests: include a public header"
#endif

#include <string>
#include <vector>

namespace fibertwin::render::internal {

struct Series {
  std::string label;
  std::string colour;  ///< CSS colour
  std::vector<double> x, y;
};

struct PlotStyle {
  int width = 720, height = 360;
  std::string title, x_label, y_label;
  std::string id;  ///< the svg element's id, for tests and links
};

/// A step-free polyline per series; `vlines` are dashed vertical markers with labels.
std::string line_plot(const std::vector<Series>& series, const PlotStyle& style,
                      const std::vector<std::pair<double, std::string>>& vlines = {});

/// Histogram of each series' x values (y unused) in `bins` equal bins over their common range.
std::string histogram(const std::vector<Series>& series, int bins, const PlotStyle& style);

/// Escapes text for HTML and SVG.
std::string escape_html(const std::string& text);

}  // namespace fibertwin::render::internal
