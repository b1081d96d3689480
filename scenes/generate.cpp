#include "scenes/generate.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "models/envelope.h"
#include "scenes/neighbours.h"

namespace fibertwin {

Layout hex_layout(int n, double pitch_mm) {
  Layout layout;
  layout.origin = "hex(" + std::to_string(n) + ")";
  if (n <= 0) return layout;
  // Rings of the hex grid up to a radius that holds n sites, sorted by (distance, angle).
  const int rings = static_cast<int>(std::ceil(std::sqrt(n / 3.0))) + 2;
  struct Site {
    long long r2;
    double angle;
    Vec2 p;
  };
  std::vector<Site> sites;
  for (int q = -rings; q <= rings; ++q)
    for (int r = -rings; r <= rings; ++r) {
      if (std::abs(q + r) > rings) continue;
      // Integer squared distance in units of pitch²/4 keeps the order exact: |p|² = q² + qr + r².
      const long long d2 = static_cast<long long>(q) * q + static_cast<long long>(q) * r +
                           static_cast<long long>(r) * r;
      const Vec2 p(pitch_mm * (q + 0.5 * r), pitch_mm * (std::sqrt(3.0) / 2.0) * r);
      double angle = std::atan2(p.y(), p.x());
      if (angle < 0) angle += 2 * std::numbers::pi;
      sites.push_back({d2, q == 0 && r == 0 ? 0.0 : angle, p});
    }
  std::sort(sites.begin(), sites.end(), [](const Site& a, const Site& b) {
    return a.r2 != b.r2 ? a.r2 < b.r2 : a.angle < b.angle;
  });
  for (int i = 0; i < n && i < static_cast<int>(sites.size()); ++i) {
    LayoutEntry e;
    e.id = i + 1;
    e.base = sites[i].p;
    layout.positioners.push_back(e);
  }
  return layout;
}

TargetSet random_field(const Model& model, const Layout& layout, const FieldOptions& options) {
  const double sep =
      options.min_separation_mm < 0 ? model.min_fiber_separation_mm : options.min_separation_mm;
  uint64_t state = options.seed * 0x2545f4914f6cdd1dULL + 7;
  std::vector<Arm> arms;
  std::vector<JointPose> start;
  for (const LayoutEntry& e : layout.positioners) {
    // As make_scene mounts it: a calibrated unit's own arms and ranges (DESI's differ from the
    // model's by up to 0.9 mm), so its targets lie in its own annulus.
    arms.push_back(layout_arm(model, e, layout.origin));
    start.push_back(e.start.value_or(JointPose{model.alpha.datum, model.beta.datum}));
  }
  std::vector<std::vector<int>> neighbours(arms.size());
  for (auto [i, j] : neighbour_pairs(arms, model)) {
    neighbours[i].push_back(j);
    neighbours[j].push_back(i);
  }
  // Placed targets and their final poses, for the separation and clearance tests.
  std::vector<bool> placed(arms.size(), false);
  std::vector<Vec2> fiber(arms.size());
  std::vector<JointPose> final_pose(arms.size());

  auto clears = [&](size_t i, const JointPose& pose) {
    // Against placed final poses, and the start pose of the others (where they may stay).
    for (int j : neighbours[i]) {
      const JointPose other = placed[j] ? final_pose[j] : start[j];
      for (const EnvelopeLayer& layer : model.layers)
        if (capsule_clearance(layer_capsule(arms[i], layer, pose),
                              layer_capsule(arms[j], layer, other)) <= 0)
          return false;
    }
    return true;
  };

  TargetSet set;
  set.origin = "random(seed " + std::to_string(options.seed) + ")";
  // Places target `p` for unit i if a parity's final pose clears what is placed (of those, the
  // faster from the start).
  auto place = [&](size_t i, const Vec2& p, double priority) {
    std::optional<JointPose> best;
    double best_time = 0;
    for (Parity parity : {Parity::kR, Parity::kL}) {
      auto pose = inverse_kinematics(arms[i], p, parity, start[i].alpha);
      if (!pose || in_keep_out(arms[i], *pose) || !clears(i, *pose)) continue;
      const double t = move_time(arms[i], start[i], *pose);
      if (!best || t < best_time) best = pose, best_time = t;
    }
    if (!best) return false;
    placed[i] = true;
    fiber[i] = p;
    final_pose[i] = *best;
    Target t;
    t.id = layout.positioners[i].id;
    t.position = p;
    t.priority = priority;
    if (!options.open_parities) t.parity = parity_of(best->beta);
    set.targets.push_back(t);
    return true;
  };
  // With parking spots, who wants a target is drawn first and the others are parked before any
  // target is drawn, so that the targets keep their separation and clearance from the parked.
  std::vector<uint8_t> wants(arms.size(), 0);
  if (!options.parking.empty()) {
    for (size_t i = 0; i < arms.size(); ++i) wants[i] = unit_uniform(state) < options.fill_fraction;
    std::unordered_map<int, size_t> index;
    for (size_t i = 0; i < layout.positioners.size(); ++i) index[layout.positioners[i].id] = i;
    for (const auto& [id, spot] : options.parking) {
      auto it = index.find(id);
      if (it == index.end() || wants[it->second] || placed[it->second] ||
          !layout.positioners[it->second].enabled)
        continue;
      place(it->second, spot, -1);
    }
  }
  for (size_t i = 0; i < arms.size(); ++i) {
    const bool wanted =
        options.parking.empty() ? unit_uniform(state) < options.fill_fraction : wants[i] != 0;
    if (!wanted || !layout.positioners[i].enabled) continue;
    const double lo = std::abs(arms[i].l2 - arms[i].l1), hi = arms[i].l2 + arms[i].l1;
    for (int attempt = 0; attempt < options.attempts; ++attempt) {
      // Uniform in the annulus by area.
      const double r = std::sqrt(lo * lo + (hi * hi - lo * lo) * unit_uniform(state));
      const double phi = 2 * std::numbers::pi * unit_uniform(state);
      const Vec2 p = arms[i].base + r * Vec2(std::cos(phi), std::sin(phi));
      bool far = true;
      for (int j : neighbours[i])
        if (placed[j] && (fiber[j] - p).norm() < sep) far = false;
      if (far && place(i, p, 0)) break;
    }
  }
  return set;
}

}  // namespace fibertwin
