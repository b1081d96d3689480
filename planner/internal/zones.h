// The elliptical avoidance zones of eq. (6)-(7) and the squared repulsive term of design.md §4.
//
// Each positioner carries one ellipse per layer, centred on the layer's capsule and aligned with
// the beta arm, that contains the capsule grown by a margin. For a pair, the weighted distance
// x = sqrt(Δᵀ Σ⁻¹ Δ) between the zone centres uses Σ = 2(Σ_i + Σ_j), the shape matrix of an
// ellipse that contains the Minkowski sum of the two zones: x > 1 proves the zones apart, and the
// transformation turns the pair's ellipses into the paper's circles. The repulsion on i is
//   φ_i(x) = ((x² − D_i²) / (x² − d²))²  for d < x < D_i, else 0,
// zero with zero slope at D_i, unbounded as x → d, where d is the weighted distance below which
// the reference capsules must intersect (so the guard never lets a pair reach it).
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <vector>

#include "models/kinematics.h"
#include "planner/internal/arm_frame.h"
#include "planner/zone.h"

namespace fibertwin {

/// The smallest ellipse (semi-axes along and across) containing a capsule of half-length `h`
/// and radius `r` centred on its axis.
void containing_ellipse(double h, double r, double* semi_major, double* semi_minor);

/// The zones of every layer of `model`, containing the capsules grown by `margin_mm`.
std::vector<Zone> make_zones(const Model& model, double margin_mm);

/// x² for a pair of positioners at the given poses, for one zone (layer).
double weighted_distance_sq(const Arm& arm_i, const JointPose& pose_i, const Arm& arm_j,
                            const JointPose& pose_j, const Zone& zone);

/// x² and its gradient with respect to (alpha_i, beta_i, alpha_j, beta_j).
struct WeightedDistance {
  double x2 = 0;
  double grad[4] = {0, 0, 0, 0};
};
WeightedDistance weighted_distance_with_gradient(const Arm& arm_i, const JointPose& pose_i,
                                                 const Arm& arm_j, const JointPose& pose_j,
                                                 const Zone& zone);

/// The same from frames computed once per step (the planner's hot path).
double weighted_distance_sq(const Arm& arm_i, const ArmFrame& frame_i, const Arm& arm_j,
                            const ArmFrame& frame_j, const Zone& zone);
WeightedDistance weighted_distance_with_gradient(const Arm& arm_i, const ArmFrame& frame_i,
                                                 const Arm& arm_j, const ArmFrame& frame_j,
                                                 const Zone& zone);

/// A fixed obstacle (Arm::fixed_radius R) has for zone its own disc, Σ = R²·I; `zone.singular`
/// holds for two capsules, and this is the d of a capsule of `layer` against such a disc.
double obstacle_singular(const Zone& zone, const EnvelopeLayer& layer, double fixed_radius);

/// φ(x²) and dφ/d(x²) for avoidance zone D and singular level d (both as weighted distances).
/// x² below d² is clamped just above it: the result is always finite.
void repulsion(double x2, double avoid, double singular, double* value, double* slope);

}  // namespace fibertwin
