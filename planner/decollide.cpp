#include "planner/decollide.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "models/envelope.h"
#include "models/units.h"
#include "scenes/neighbours.h"
#include "scenes/validate.h"

namespace fibertwin {

namespace {

constexpr double kGridDeg = 0.5;
constexpr int kHalfSpan = 180;  // grid cells each side: ±90°

struct Offset {
  int da, db;
};

// Every offset of the grid, the quickest to reach first (then the least travel of both joints,
// then the offsets themselves, so that the order is total).
std::vector<Offset> offsets_by_time(double alpha_speed, double beta_speed) {
  std::vector<Offset> out;
  for (int a = -kHalfSpan; a <= kHalfSpan; ++a)
    for (int b = -kHalfSpan; b <= kHalfSpan; ++b)
      if (a != 0 || b != 0) out.push_back({a, b});
  auto time = [&](const Offset& o) {
    return std::max(std::abs(o.da) / alpha_speed, std::abs(o.db) / beta_speed);
  };
  std::sort(out.begin(), out.end(), [&](const Offset& x, const Offset& y) {
    const double tx = time(x), ty = time(y);
    if (tx != ty) return tx < ty;
    const int lx = std::abs(x.da) + std::abs(x.db), ly = std::abs(y.da) + std::abs(y.db);
    if (lx != ly) return lx < ly;
    return x.da != y.da ? x.da < y.da : x.db < y.db;
  });
  return out;
}

class Separation {
 public:
  Separation(const Scene& scene, const PlannerParams& params)
      : s_(scene), dt_(params.dt_s), guard_(params.guard_clearance_mm), near_(scene.arms.size()) {
    for (const auto& [i, j] : neighbour_pairs(scene.arms, scene.model)) {
      near_[i].push_back(j);
      near_[j].push_back(i);
    }
    pose_.resize(scene.arms.size());
    for (size_t i = 0; i < pose_.size(); ++i)
      pose_[i] = {quantize_angle(scene.start[i].alpha), quantize_angle(scene.start[i].beta)};
  }

  DecollideResult run();

 private:
  using Path = std::vector<JointPose>;  // the samples after the current pose

  double clearance(size_t i, const JointPose& q, size_t j) const {
    return pose_clearance(s_, i, q, j, pose_[j]);
  }
  bool touching(size_t i) const {
    for (int j : near_[i])
      if (clearance(i, pose_[i], j) < 0) return true;
    return false;
  }
  std::optional<Path> quickest_way_clear(size_t i);
  Path straight(size_t i, const JointPose& to) const;
  bool passes(size_t i, const Path& path) const;
  std::vector<std::pair<size_t, size_t>> touching_pairs() const;  // by index, i < j
  DecollideResult::Pair named(size_t i, size_t j, double start_mm) const;

  const Scene& s_;
  double dt_, guard_;
  std::vector<std::vector<int>> near_;
  std::vector<JointPose> pose_;
  std::map<std::pair<double, double>, std::vector<Offset>> offsets_;  // by the joint speeds
};

Separation::Path Separation::straight(size_t i, const JointPose& to) const {
  const Arm& arm = s_.arms[i];
  const JointPose from = pose_[i];
  const double steps_needed =
      std::max(std::abs(to.alpha - from.alpha) / (arm.alpha.max_speed * dt_),
               std::abs(to.beta - from.beta) / (arm.beta.max_speed * dt_));
  const long steps = std::max(1L, static_cast<long>(std::ceil(steps_needed - 1e-9)));
  Path out;
  for (long k = 1; k <= steps; ++k) {
    const double f = static_cast<double>(k) / static_cast<double>(steps);
    out.push_back(k == steps ? to
                             : JointPose{quantize_angle(from.alpha + f * (to.alpha - from.alpha)),
                                         quantize_angle(from.beta + f * (to.beta - from.beta))});
  }
  return out;
}

// Every step of the path against every neighbour holding where it is, per layer: a pair that
// overlaps may not get deeper (less the slack) until a sample finds it apart, a pair apart may
// not touch, and one clear by the guard's clearance stays so.
bool Separation::passes(size_t i, const Path& path) const {
  const Arm& arm = s_.arms[i];
  // The mover's poses and frames at every sample, once (not per neighbour and layer).
  std::vector<JointPose> poses{pose_[i]};
  poses.insert(poses.end(), path.begin(), path.end());
  std::vector<ArmFrame> frames;
  for (const JointPose& q : poses) frames.push_back(arm_frame(arm, q));
  std::vector<double> c(poses.size());
  for (int j : near_[i]) {
    const Motion hold{&s_.arms[j], pose_[j], pose_[j]};
    for (const EnvelopeLayer& layer : s_.model.layers) {
      const Capsule theirs = layer_capsule(s_.arms[j], layer, pose_[j]);
      for (size_t k = 0; k < poses.size(); ++k)
        c[k] = capsule_clearance(frame_capsule(frames[k], layer), theirs);
      double floor = c[0] < 0 ? c[0] - kSeparatingSlackMm : c[0] < guard_ ? 0.0 : guard_;
      for (size_t k = 1; k < poses.size(); ++k) {
        const Motion mine{&arm, poses[k - 1], poses[k]};
        if (c[k - 1] - pair_sweep_bound(mine, hold, layer) < floor &&
            !swept_clear(mine, hold, layer, floor))
          return false;
        if (floor < 0 && c[k] >= 0) floor = 0;
      }
    }
  }
  return true;
}

std::optional<Separation::Path> Separation::quickest_way_clear(size_t i) {
  const Arm& arm = s_.arms[i];
  const double grid = kGridDeg * kRadPerDeg;
  // The neighbours hold where they are: their capsules, [neighbour * layers + layer].
  const size_t layers = s_.model.layers.size();
  std::vector<Capsule> fixed;
  for (int j : near_[i])
    for (const EnvelopeLayer& layer : s_.model.layers)
      fixed.push_back(layer_capsule(s_.arms[j], layer, pose_[j]));
  std::vector<Offset>& offsets = offsets_[{arm.alpha.max_speed, arm.beta.max_speed}];
  if (offsets.empty()) offsets = offsets_by_time(arm.alpha.max_speed, arm.beta.max_speed);
  auto clears = [&](const ArmFrame& f, double threshold) {
    for (size_t k = 0; k < fixed.size(); ++k)
      if (capsule_clearance(frame_capsule(f, s_.model.layers[k % layers]), fixed[k]) < threshold)
        return false;
    return true;
  };
  // A sine and cosine per grid angle, not per candidate (they were half the time): the frames
  // they give are within 1e-12 mm of arm_frame's, a filter; a candidate it passes is measured
  // again from its own frame.
  const int cells = 2 * kHalfSpan + 1;
  std::vector<double> qa(cells), qb(cells);
  std::vector<Vec2> dir_a(cells), turn_b(cells);
  for (int k = 0; k < cells; ++k) {
    qa[k] = quantize_angle(pose_[i].alpha + (k - kHalfSpan) * grid);
    qb[k] = quantize_angle(pose_[i].beta + (k - kHalfSpan) * grid);
    dir_a[k] = Vec2(std::cos(arm.orient + qa[k]), std::sin(arm.orient + qa[k]));
    turn_b[k] = Vec2(std::cos(qb[k]), std::sin(qb[k]));
  }
  for (const Offset& o : offsets) {
    const int ka = o.da + kHalfSpan, kb = o.db + kHalfSpan;
    const JointPose q{qa[ka], qb[kb]};
    if (q.alpha < arm.alpha.min || q.alpha > arm.alpha.max || q.beta < arm.beta.min ||
        q.beta > arm.beta.max)
      continue;
    const Vec2& a = dir_a[ka];
    const Vec2& b = turn_b[kb];
    ArmFrame approx;
    approx.alpha_dir = a;
    approx.beta_dir = Vec2(a.x() * b.x() - a.y() * b.y(), a.y() * b.x() + a.x() * b.y());
    approx.elbow = arm.base + arm.l1 * a;
    if (!clears(approx, guard_ - 1e-9) || !clears(arm_frame(arm, q), guard_)) continue;
    Path path = straight(i, q);
    if (passes(i, path)) return path;
  }
  return std::nullopt;
}

std::vector<std::pair<size_t, size_t>> Separation::touching_pairs() const {
  std::vector<std::pair<size_t, size_t>> out;
  for (size_t i = 0; i < near_.size(); ++i)
    for (int j : near_[i])
      if (static_cast<size_t>(j) > i && clearance(i, pose_[i], j) < 0) out.emplace_back(i, j);
  return out;
}

// Pair (i, j) as the report names it, by ids, the smaller first; its clearance now is the final.
DecollideResult::Pair Separation::named(size_t i, size_t j, double start_mm) const {
  const int a = s_.layout.positioners[i].id, b = s_.layout.positioners[j].id;
  return {std::min(a, b), std::max(a, b), start_mm, clearance(i, pose_[i], j)};
}

DecollideResult Separation::run() {
  const size_t n = pose_.size();
  DecollideResult r;
  const std::vector<std::pair<size_t, size_t>> touching_at_start = touching_pairs();
  std::vector<double> start_mm;
  for (const auto& [i, j] : touching_at_start) start_mm.push_back(clearance(i, pose_[i], j));
  Trajectory& t = r.trajectory;
  t.positioners = n;
  auto sample = [&] {
    t.times.push_back(static_cast<double>(t.samples()) * dt_);
    for (const JointPose& q : pose_) {
      t.alpha.push_back(q.alpha);
      t.beta.push_back(q.beta);
    }
  };
  sample();
  const std::vector<JointPose> start = pose_;
  // The quickest separations first, and beside them, at the same time, every other one whose
  // unit is no neighbour of a unit already moving (so each moves among neighbours that hold, as
  // its way was planned). A way is planned again only when a neighbour has moved. Every round
  // leaves its movers clear of all their neighbours, so the touching pairs only decrease.
  std::vector<std::optional<Path>> best(n);
  std::vector<uint8_t> stale(n, 1);
  for (;;) {
    std::vector<size_t> ready;
    for (size_t i = 0; i < n; ++i) {
      if (!s_.layout.positioners[i].enabled || !touching(i)) continue;
      if (stale[i]) best[i] = quickest_way_clear(i), stale[i] = 0;
      if (best[i]) ready.push_back(i);
    }
    if (ready.empty()) break;
    std::stable_sort(ready.begin(), ready.end(),
                     [&](size_t x, size_t y) { return best[x]->size() < best[y]->size(); });
    std::vector<uint8_t> taken(n, 0);
    std::vector<size_t> round;
    size_t longest = 0;
    for (size_t i : ready) {
      if (taken[i]) continue;
      round.push_back(i);
      longest = std::max(longest, best[i]->size());
      taken[i] = 1;
      for (int j : near_[i]) taken[j] = 1;
    }
    for (size_t k = 0; k < longest; ++k) {
      for (size_t i : round) pose_[i] = (*best[i])[std::min(k, best[i]->size() - 1)];
      sample();
    }
    for (size_t i : round) {
      stale[i] = 1;
      for (int j : near_[i]) stale[j] = 1;
    }
  }
  r.end = pose_;
  for (size_t k = 0; k < touching_at_start.size(); ++k)
    r.touching.push_back(
        named(touching_at_start[k].first, touching_at_start[k].second, start_mm[k]));
  for (const auto& [i, j] : touching_pairs())
    r.remaining.push_back(named(i, j, clearance(i, pose_[i], j)));
  for (auto* list : {&r.touching, &r.remaining})
    std::sort(list->begin(), list->end(), [](const auto& x, const auto& y) {
      return std::pair{x.id_a, x.id_b} < std::pair{y.id_a, y.id_b};
    });
  for (size_t i = 0; i < n; ++i)
    if (!(pose_[i] == start[i]))
      r.moved.push_back({s_.layout.positioners[i].id,
                         (pose_[i].alpha - start[i].alpha) * kDegPerRad,
                         (pose_[i].beta - start[i].beta) * kDegPerRad});
  std::sort(r.moved.begin(), r.moved.end(),
            [](const auto& a, const auto& b) { return a.id < b.id; });
  return r;
}

}  // namespace

DecollideResult decollide(const Scene& scene, const PlannerParams& params) {
  return Separation(scene, params).run();
}

}  // namespace fibertwin
