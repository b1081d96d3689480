// The reference collision envelope: per layer one capsule along the beta arm (design.md §2-3),
// the exact distance between two capsules, and a certified sweep of linearly interpolated
// motion. The planner's guard, `fibertwin check` and the tests all use these functions.
#pragma once

#include "models/kinematics.h"

namespace fibertwin {

struct Capsule {
  Vec2 a, b;  ///< axis end points, mm
  double radius = 0;
};

/// The capsule of `layer` for a positioner at `pose`.
Capsule layer_capsule(const Arm& arm, const EnvelopeLayer& layer, const JointPose& pose);

/// Distance between segments [p0,p1] and [q0,q1]; `s`, `t` (optional) receive the parameters
/// in [0,1] of the closest points.
double segment_distance(const Vec2& p0, const Vec2& p1, const Vec2& q0, const Vec2& q1,
                        double* s = nullptr, double* t = nullptr);

/// Signed clearance: distance between the two capsules' surfaces (negative when they overlap).
double capsule_clearance(const Capsule& a, const Capsule& b);

/// An upper bound on how far any point of the layer's capsule moves while the joints move
/// linearly by (d_alpha, d_beta).
double sweep_bound(const Arm& arm, const EnvelopeLayer& layer, double d_alpha, double d_beta);

/// One positioner's linear move between two poses over a sample interval.
struct Motion {
  const Arm* arm;
  JointPose from, to;
};

/// Is the clearance of `layer` between the two motions at least `threshold` for every instant
/// of the interval? Conservative: it may answer false for a motion that only comes within
/// `resolution_mm` of the threshold, never true for one that violates it.
bool swept_clear(const Motion& a, const Motion& b, const EnvelopeLayer& layer, double threshold,
                 double resolution_mm = 1e-3);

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

}  // namespace fibertwin
