#include "scenes/validate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "models/error.h"
#include "scenes/format.h"

namespace fibertwin {

namespace {

// Indices of `points` sorted by x, for the sweeps below.
std::vector<size_t> by_x(const std::vector<Vec2>& points) {
  std::vector<size_t> order(points.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return points[a].x() < points[b].x(); });
  return order;
}

}  // namespace

void check_layout_units(const Layout& layout, const Model& model) {
  const size_t n = layout.positioners.size();
  if (n < 2 || !(model.pitch_mm > 0)) return;
  std::vector<Vec2> bases;
  for (const LayoutEntry& e : layout.positioners) bases.push_back(e.base);
  const std::vector<size_t> order = by_x(bases);
  // Nearest-neighbour distance of every base by a sweep in x: the inner loop stops as soon as
  // the x gap alone exceeds the best distance found.
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  for (size_t k = 0; k < n; ++k) {
    const size_t i = order[k];
    for (size_t m = k + 1; m < n; ++m) {
      const size_t j = order[m];
      const double dx = bases[j].x() - bases[i].x();
      if (dx > nearest[i] && dx > nearest[j]) break;
      const double d = (bases[j] - bases[i]).norm();
      nearest[i] = std::min(nearest[i], d);
      nearest[j] = std::min(nearest[j], d);
    }
  }
  std::nth_element(nearest.begin(), nearest.begin() + static_cast<long>(n / 2), nearest.end());
  const double median = nearest[n / 2];
  if (median < model.pitch_mm / 10)
    throw InputError(layout.origin, 0,
                     "the median spacing of neighbouring bases is " + fixed(median, 6) +
                         " mm, far below the pitch of model '" + model.name + "' (" +
                         fixed(model.pitch_mm, 3) +
                         " mm): fibertwin reads lengths in mm; is the layout in metres? "
                         "(multiply x_mm and y_mm by 1000)",
                     ExitCode::kInvalidScene);
}

std::vector<CloseTargets> close_targets(const TargetSet& targets, double min_separation_mm) {
  std::vector<CloseTargets> out;
  if (!(min_separation_mm > 0)) return out;
  std::vector<Vec2> points;
  for (const Target& t : targets.targets) points.push_back(t.position);
  const std::vector<size_t> order = by_x(points);
  for (size_t k = 0; k < order.size(); ++k)
    for (size_t m = k + 1; m < order.size(); ++m) {
      const size_t i = order[k], j = order[m];
      if (points[j].x() - points[i].x() >= min_separation_mm) break;
      const double d = (points[j] - points[i]).norm();
      if (d < min_separation_mm) out.push_back({std::min(i, j), std::max(i, j), d});
    }
  std::sort(out.begin(), out.end(), [](const CloseTargets& p, const CloseTargets& q) {
    return p.a != q.a ? p.a < q.a : p.b < q.b;
  });
  return out;
}

std::string describe_close_targets(const TargetSet& targets, const std::vector<CloseTargets>& pairs,
                                   double min_separation_mm, size_t max_listed) {
  std::string s = std::to_string(pairs.size()) +
                  " pair(s) of targets closer than the minimum fiber separation " +
                  fixed(min_separation_mm, 3) + " mm:";
  for (size_t k = 0; k < pairs.size() && k < max_listed; ++k) {
    const Target& a = targets.targets[pairs[k].a];
    const Target& b = targets.targets[pairs[k].b];
    s += " ids " + std::to_string(a.id) + " and " + std::to_string(b.id) + " at " +
         fixed(pairs[k].distance_mm, 3) + " mm (lines " + std::to_string(a.line) + ", " +
         std::to_string(b.line) + ");";
  }
  if (pairs.size() > max_listed)
    s += " and " + std::to_string(pairs.size() - max_listed) + " more;";
  s += " move or drop one target of each pair, or plan the rest with --skip-invalid";
  return s;
}

}  // namespace fibertwin
