#include "scenes/validate.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "models/envelope.h"
#include "models/error.h"
#include "scenes/format.h"
#include "scenes/neighbours.h"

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

double pose_clearance(const Scene& s, size_t i, const JointPose& pi, size_t j,
                      const JointPose& pj) {
  double c = 1e300;
  for (const EnvelopeLayer& layer : s.model.layers)
    c = std::min(c, capsule_clearance(layer_capsule(s.arms[i], layer, pi),
                                      layer_capsule(s.arms[j], layer, pj)));
  return c;
}

bool accepted_start_contact(const Scene& scene, int i, int j) {
  const std::pair<int, int> key{std::min(i, j), std::max(i, j)};
  return std::find(scene.accepted_start_contacts.begin(), scene.accepted_start_contacts.end(),
                   key) != scene.accepted_start_contacts.end();
}

std::vector<std::pair<int, int>> start_collisions(const Scene& scene) {
  std::vector<std::pair<int, int>> out;
  for (const auto& [i, j] : neighbour_pairs(scene.arms, scene.model))
    if (!accepted_start_contact(scene, i, j) &&
        pose_clearance(scene, i, scene.start[i], j, scene.start[j]) < 0)
      out.emplace_back(std::min(i, j), std::max(i, j));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<JointPose> target_poses(const Scene& scene, size_t i) {
  std::vector<JointPose> out;
  if (scene.target_of[i] < 0) return out;
  const Target& t = scene.targets.targets[scene.target_of[i]];
  for (Parity parity : {Parity::kR, Parity::kL}) {
    if (t.parity && *t.parity != parity) continue;
    if (auto pose = inverse_kinematics(scene.arms[i], t.position, parity, scene.start[i].alpha);
        pose && !in_keep_out(scene.arms[i], *pose))
      out.push_back(*pose);
  }
  return out;
}

void make_plannable(Scene& scene, bool skip_invalid) {
  const auto where = [](const std::string& file, long line) {
    return file + ":" + std::to_string(line);
  };
  for (const auto& [i, j] : start_collisions(scene)) {
    if (!skip_invalid)
      throw InputError(
          scene.layout.origin, scene.layout.positioners[i].line,
          "positioners " + std::to_string(scene.layout.positioners[i].id) + " and " +
              std::to_string(scene.layout.positioners[j].id) +
              " already collide in their start poses (fibertwin decollide separates them)",
          ExitCode::kInvalidScene);
    for (const auto& [self, other] : {std::pair{i, j}, std::pair{j, i}}) {
      LayoutEntry& e = scene.layout.positioners[self];
      scene.skipped.push_back({e.id, "positioner",
                               "start pose collides with positioner " +
                                   std::to_string(scene.layout.positioners[other].id) +
                                   " (disabled)",
                               where(scene.layout.origin, e.line)});
      e.enabled = false;
      scene.target_of[self] = -1;
    }
    scene.accepted_start_contacts.emplace_back(i, j);
  }
  // A target inside the patrol annulus but beyond the hard stops in every allowed parity.
  std::string ids;
  size_t count = 0;
  long first_line = 0;
  for (size_t i = 0; i < scene.arms.size(); ++i) {
    if (scene.target_of[i] < 0 || !scene.layout.positioners[i].enabled ||
        !target_poses(scene, i).empty())
      continue;
    const Target& t = scene.targets.targets[scene.target_of[i]];
    if (skip_invalid) {
      scene.skipped.push_back({t.id, "target",
                               "unreachable within the joint ranges (and keep-out) in every allowed parity",
                               where(scene.targets.origin, t.line)});
      scene.target_of[i] = -1;
      continue;
    }
    if (count++ == 0) first_line = t.line;
    if (count <= 10) ids.append(" ").append(std::to_string(t.id));
  }
  if (count > 0)
    throw InputError(
        scene.targets.origin, first_line,
        std::to_string(count) +
            " target(s) unreachable within the joint ranges (and keep-out) in every allowed "
            "parity (ids" +
            ids +
            (count > 10 ? " ..." : "") +
            "): change their parity or position, or plan the rest with --skip-invalid",
        ExitCode::kInvalidScene);
}

}  // namespace fibertwin
