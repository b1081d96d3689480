#include "models/envelope.h"

#include <algorithm>
#include <cmath>

namespace fibertwin {

namespace {

JointPose lerp(const JointPose& a, const JointPose& b, double t) {
  return {a.alpha + (b.alpha - a.alpha) * t, a.beta + (b.beta - a.beta) * t};
}

// One motion's capsule of one layer along its move. A motion that holds is at its first pose at
// every instant (to the bit: from + 0 · t), so its capsule is made once: the timed search checks
// holds against its neighbours' steps a million times a plan (a tenth of the default field's).
// The capsules a caller has at the two ends are taken where the interpolation gives those poses.
class Along {
 public:
  Along(const Motion& m, const EnvelopeLayer& layer, const Capsule* at_from = nullptr,
        const Capsule* at_to = nullptr)
      : m_(m),
        layer_(layer),
        still_(m.from == m.to),
        held_(still_ ? (at_from ? *at_from : layer_capsule(*m.arm, layer, m.from))
                     : Capsule{Vec2::Zero(), Vec2::Zero(), 0}),
        from_(at_from && lerp(m.from, m.to, 0) == m.from ? at_from : nullptr),
        to_(at_to && lerp(m.from, m.to, 1) == m.to ? at_to : nullptr) {}
  Capsule at(double t) const {
    if (still_) return held_;
    if (t == 0 && from_) return *from_;
    if (t == 1 && to_) return *to_;
    return layer_capsule(*m_.arm, layer_, lerp(m_.from, m_.to, t));
  }

 private:
  const Motion& m_;
  const EnvelopeLayer& layer_;
  bool still_;
  Capsule held_;
  const Capsule* from_;
  const Capsule* to_;
};

double clearance_at(const Along& a, const Along& b, double t) {
  return capsule_clearance(a.at(t), b.at(t));
}

// Combined displacement bound of both capsules over the whole interval.
double pair_sweep(const Motion& a, const Motion& b, const EnvelopeLayer& layer) {
  return sweep_bound(*a.arm, layer, a.to.alpha - a.from.alpha, a.to.beta - a.from.beta) +
         sweep_bound(*b.arm, layer, b.to.alpha - b.from.alpha, b.to.beta - b.from.beta);
}

// The clearance is Lipschitz in t with constant `sweep` (the combined displacement bound), so
// on [t0, t1] with end values c0, c1 it cannot fall below (c0 + c1 - sweep·(t1 - t0)) / 2.
double interval_lower_bound(double c0, double c1, double sweep, double width) {
  return 0.5 * (c0 + c1 - sweep * width);
}

}  // namespace

double sweep_bound(const Arm& arm, const EnvelopeLayer& layer, double d_alpha, double d_beta) {
  // A point at s along the beta arm moves at most l1·|dα| + |s|·|dα + dβ|.
  const double s_max = std::max(std::abs(layer.s0_mm), std::abs(layer.s1_mm));
  return arm.l1 * std::abs(d_alpha) + s_max * std::abs(d_alpha + d_beta);
}

bool swept_clear(const Motion& a, const Motion& b, const EnvelopeLayer& layer, double threshold,
                 double resolution_mm) {
  return swept_clear(a, b, layer, threshold, KnownCapsules{}, resolution_mm);
}

bool swept_clear(const Motion& a, const Motion& b, const EnvelopeLayer& layer, double threshold,
                 const KnownCapsules& known, double resolution_mm) {
  const double sweep = pair_sweep(a, b, layer);
  const Along along_a(a, layer, known.a_from, known.a_to),
      along_b(b, layer, known.b_from, known.b_to);
  const double c0 = clearance_at(along_a, along_b, 0), c1 = clearance_at(along_a, along_b, 1);
  if (c0 < threshold || c1 < threshold) return false;
  if (interval_lower_bound(c0, c1, sweep, 1) >= threshold) return true;
  // Bisect the intervals whose bound does not yet prove the threshold (explicit stack, bounded).
  struct Interval {
    double t0, t1, c0, c1;
  };
  Interval stack[64];
  int top = 0;
  stack[top++] = {0, 1, c0, c1};
  while (top > 0) {
    const Interval iv = stack[--top];
    const double width = iv.t1 - iv.t0;
    if (interval_lower_bound(iv.c0, iv.c1, sweep, width) >= threshold) continue;
    if (sweep * width < resolution_mm || top + 2 > 64) return false;
    const double tm = 0.5 * (iv.t0 + iv.t1);
    const double cm = clearance_at(along_a, along_b, tm);
    if (cm < threshold) return false;
    stack[top++] = {tm, iv.t1, cm, iv.c1};
    stack[top++] = {iv.t0, tm, iv.c0, cm};
  }
  return true;
}

bool swept_apart(const Motion& a, const Motion& b, const EnvelopeLayer& layer, double threshold,
                 double resolution_mm, int max_evaluations) {
  // The clearance at (s, u), a at s and b at u along their moves, is Lipschitz with constants
  // la in s and lb in u; a cell [s0,s1]x[u0,u1] with centre value c cannot fall below
  // c - (la·ws + lb·wu) / 2. Cells are split across their longer side (in mm of sweep).
  const double la = sweep_bound(*a.arm, layer, a.to.alpha - a.from.alpha, a.to.beta - a.from.beta);
  const double lb = sweep_bound(*b.arm, layer, b.to.alpha - b.from.alpha, b.to.beta - b.from.beta);
  const Along along_a(a, layer), along_b(b, layer);
  auto clearance = [&](double s, double u) {
    return capsule_clearance(along_a.at(s), along_b.at(u));
  };
  struct Cell {
    double s0, s1, u0, u1;
  };
  Cell stack[128];
  int top = 0, evaluations = 0;
  stack[top++] = {0, 1, 0, 1};
  while (top > 0) {
    const Cell c = stack[--top];
    const double ws = la * (c.s1 - c.s0), wu = lb * (c.u1 - c.u0);
    const double centre = clearance(0.5 * (c.s0 + c.s1), 0.5 * (c.u0 + c.u1));
    if (centre < threshold || ++evaluations > max_evaluations) return false;
    if (centre - 0.5 * (ws + wu) >= threshold) continue;
    if (ws + wu < resolution_mm || top + 2 > 128) return false;
    if (ws >= wu) {
      const double m = 0.5 * (c.s0 + c.s1);
      stack[top++] = {c.s0, m, c.u0, c.u1};
      stack[top++] = {m, c.s1, c.u0, c.u1};
    } else {
      const double m = 0.5 * (c.u0 + c.u1);
      stack[top++] = {c.s0, c.s1, c.u0, m};
      stack[top++] = {c.s0, c.s1, m, c.u1};
    }
  }
  return true;
}

SweptClearance swept_min_clearance(const Motion& a, const Motion& b, const EnvelopeLayer& layer,
                                   double resolution_mm, int max_evaluations) {
  const double sweep = pair_sweep(a, b, layer);
  SweptClearance best;
  const Along along_a(a, layer), along_b(b, layer);
  const double c0 = clearance_at(along_a, along_b, 0), c1 = clearance_at(along_a, along_b, 1);
  best.value = c0;
  best.at = 0;
  if (c1 < best.value) best = {c1, 0, 1, true};
  best.lower = best.value;
  struct Interval {
    double t0, t1, c0, c1;
  };
  std::vector<Interval> work{{0, 1, c0, c1}};
  double lower = best.value;
  int evaluations = 0;
  while (!work.empty()) {
    if (++evaluations > max_evaluations) {
      // Out of budget: what is left is bounded from below, not resolved.
      for (const Interval& iv : work)
        lower = std::min(lower, interval_lower_bound(iv.c0, iv.c1, sweep, iv.t1 - iv.t0));
      best.complete = false;
      break;
    }
    const Interval iv = work.back();
    work.pop_back();
    const double width = iv.t1 - iv.t0;
    const double bound = interval_lower_bound(iv.c0, iv.c1, sweep, width);
    if (bound >= best.value - resolution_mm) {
      lower = std::min(lower, bound);
      continue;
    }
    if (sweep * width < resolution_mm) {
      lower = std::min(lower, bound);
      continue;
    }
    const double tm = 0.5 * (iv.t0 + iv.t1);
    const double cm = clearance_at(along_a, along_b, tm);
    if (cm < best.value) best = {cm, 0, tm, true};
    work.push_back({tm, iv.t1, cm, iv.c1});
    work.push_back({iv.t0, tm, iv.c0, cm});
  }
  best.lower = std::min(lower, best.value);
  return best;
}

}  // namespace fibertwin
