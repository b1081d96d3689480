// The reference collision envelope: per layer one capsule along the beta arm (design.md §2-3),
// the exact distance between two capsules, and a certified sweep of linearly interpolated
// motion. The planner's guard, `fibertwin check` and the tests all use these functions.
#pragma once

#include <algorithm>
#include <cmath>

#include "models/kinematics.h"

namespace fibertwin {

struct Capsule {
  Vec2 a, b;  ///< axis end points, mm
  double radius = 0;
};

/// A positioner's trigonometry at one pose: computed once per step by the planner and shared
/// by every pair (measured: sin/cos was 42 % of planning time when each pair recomputed it).
struct ArmFrame {
  Vec2 alpha_dir;            ///< unit vector of the alpha arm
  Vec2 beta_dir;             ///< unit vector of the beta arm
  Vec2 elbow;                ///< the beta joint
  double fixed_radius = -1;  ///< Arm::fixed_radius: >= 0 for a fixed round obstacle
};

/// The frame of an arm whose two arms point along `alpha_dir` and `beta_dir` (arm_frame's own
/// construction, for those that keep the directions of many poses).
inline ArmFrame arm_frame_of(const Arm& arm, const Vec2& alpha_dir, const Vec2& beta_dir) {
  ArmFrame f;
  f.alpha_dir = alpha_dir;
  f.beta_dir = beta_dir;
  f.elbow = arm.base + arm.l1 * f.alpha_dir;
  f.fixed_radius = arm.fixed_radius;
  return f;
}

inline ArmFrame arm_frame(const Arm& arm, const JointPose& pose) {
  const double a = arm.orient + pose.alpha, phi = a + pose.beta;
  return arm_frame_of(arm, Vec2(std::cos(a), std::sin(a)), Vec2(std::cos(phi), std::sin(phi)));
}

/// The capsule of `layer` for an arm in frame `f`: the one construction of a capsule. A fixed
/// obstacle is the same disc on every layer.
inline Capsule frame_capsule(const ArmFrame& f, const EnvelopeLayer& layer) {
  if (f.fixed_radius >= 0) return {f.elbow, f.elbow, f.fixed_radius};
  return {f.elbow + layer.s0_mm * f.beta_dir, f.elbow + layer.s1_mm * f.beta_dir, layer.radius_mm};
}

/// The capsule of `layer` for a positioner at `pose`.
inline Capsule layer_capsule(const Arm& arm, const EnvelopeLayer& layer, const JointPose& pose) {
  return frame_capsule(arm_frame(arm, pose), layer);
}

/// Distance between segments [p0,p1] and [q0,q1]; `s`, `t` (optional) receive the parameters
/// in [0,1] of the closest points. Inline: the planner's guard and searches call it hundreds of
/// thousands of times per plan (a quarter of a plan's time, measured).
inline double segment_distance(const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1,
                               double* s = nullptr, double* t = nullptr);

/// Signed clearance: distance between the two capsules' surfaces (negative when they overlap).
inline double capsule_clearance(const Capsule& a, const Capsule& b);

/// An upper bound on how far any point of the layer's capsule moves while the joints move
/// linearly by (d_alpha, d_beta).
double sweep_bound(const Arm& arm, const EnvelopeLayer& layer, double d_alpha, double d_beta);

/// One positioner's linear move between two poses over a sample interval.
struct Motion {
  const Arm* arm;
  JointPose from, to;
};

/// An upper bound on how far the two motions' capsules of `layer` can come towards each other:
/// the sum of their sweep bounds. A pair whose clearance before the step exceeds it by the
/// threshold is proved clear without sweeping.
inline double pair_sweep_bound(const Motion& a, const Motion& b, const EnvelopeLayer& layer) {
  return sweep_bound(*a.arm, layer, a.to.alpha - a.from.alpha, a.to.beta - a.from.beta) +
         sweep_bound(*b.arm, layer, b.to.alpha - b.from.alpha, b.to.beta - b.from.beta);
}

/// Is the clearance of `layer` between the two motions at least `threshold` for every instant
/// of the interval? Conservative: it may answer false for a motion that only comes within
/// `resolution_mm` of the threshold, never true for one that violates it.
bool swept_clear(const Motion& a, const Motion& b, const EnvelopeLayer& layer, double threshold,
                 double resolution_mm = 1e-3);

/// Capsules of the layer a caller of swept_clear already has, made as layer_capsule makes them:
/// each motion's at its first and at its last pose (null where not at hand). swept_clear takes
/// one only where its interpolation reaches that pose to the bit, so the answer is the same as
/// without them.
struct KnownCapsules {
  const Capsule* a_from = nullptr;
  const Capsule* a_to = nullptr;
  const Capsule* b_from = nullptr;
  const Capsule* b_to = nullptr;
};
bool swept_clear(const Motion& a, const Motion& b, const EnvelopeLayer& layer, double threshold,
                 const KnownCapsules& known, double resolution_mm = 1e-3);

/// Is the clearance of `layer` at least `threshold` between every pose of `a`'s motion and every
/// pose of `b`'s, whatever their timing (the swept volumes are `threshold` apart)? This holds
/// when either unit stops, starts late or runs slow within the interval: what a closed loop with
/// dropped or delayed commands needs. Conservative like swept_clear: it may answer false within
/// `resolution_mm` of the threshold, or after `max_evaluations`, never true for a violation.
bool swept_apart(const Motion& a, const Motion& b, const EnvelopeLayer& layer, double threshold,
                 double resolution_mm = 1e-3, int max_evaluations = 4096);

/// The minimum clearance over the interval, to within `resolution_mm` (the true minimum lies in
/// [lower, value]), and the fraction of the interval at which it is reached. A move too large
/// to resolve within `max_evaluations` (many turns in one interval) stops early with
/// `complete` false and `lower` still a true bound.
struct SweptClearance {
  double value = 0;
  double lower = 0;
  double at = 0;
  bool complete = true;
};
SweptClearance swept_min_clearance(const Motion& a, const Motion& b, const EnvelopeLayer& layer,
                                   double resolution_mm = 1e-4, int max_evaluations = 20000);

inline double segment_distance(const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1,
                               double* s_out, double* t_out) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Vec2 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double eps = 1e-18;
  double s = 0, t = 0;
  if (a <= eps && e <= eps) {
    s = t = 0;
  } else if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2);
      const double denom = a * e - b * b;
      s = denom > eps * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  if (s_out) *s_out = s;
  if (t_out) *t_out = t;
  return ((p0 + d1 * s) - (q0 + d2 * t)).norm();
}

inline double capsule_clearance(const Capsule& a, const Capsule& b) {
  return segment_distance(a.a, a.b, b.a, b.b) - a.radius - b.radius;
}

}  // namespace fibertwin
