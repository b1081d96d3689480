// Forward and inverse kinematics of one alpha/beta positioner (the paper's eq. 1).
#pragma once

#include <optional>

#include <Eigen/Core>

#include "models/model.h"

namespace fibertwin {

using Vec2 = Eigen::Vector2d;

/// A unit's rule near a fixed obstacle (PFS's cobraInterference table): while its alpha arm or
/// its fiber points, seen from the base, within the focal-plane angles [from, to] (radians,
/// counter-clockwise, wrapping through 0 when from > to), beta may not go below `beta_min` (the
/// arm may not open further).
struct KeepOut {
  double from = 0, to = 0;
  double beta_min = 0;
};

/// The geometry of one mounted positioner: the model's values, possibly overridden per unit.
struct Arm {
  Vec2 base = Vec2::Zero();  ///< mm, focal-plane frame
  double orient = 0;         ///< mounting rotation added to alpha, rad
  double l1 = 0, l2 = 0;     ///< alpha and beta arm lengths, mm
  JointLimits alpha, beta;   ///< hard stops and speeds, rad and rad/s
  /// >= 0: not a positioner but a fixed round obstacle (a fiducial, a camera's edge) of this
  /// radius in mm at `base`, through every envelope layer; l1 = l2 = 0 and it never moves.
  double fixed_radius = -1;
  std::optional<KeepOut> keep_out;  ///< empty for almost every unit

  bool fixed() const { return fixed_radius >= 0; }
};

/// The model's arm mounted at `base` with rotation `orient` (rad).
Arm make_arm(const Model& model, Vec2 base, double orient);

struct JointPose {
  double alpha = 0;  ///< rad
  double beta = 0;   ///< rad
  /// Exactly the same angles: the planner's poses lie on the file's grid, so holding still
  /// means equal.
  bool operator==(const JointPose&) const = default;
};

/// `R`: beta in (0, 180°); `L`: beta in (180°, 360°), equivalently (-180°, 0) (design.md §1).
enum class Parity { kR, kL };
char parity_letter(Parity p);
/// The parity of a pose; beta on 0 or 180° (a singular pose) counts as R.
Parity parity_of(double beta);

/// Position of the beta joint (the elbow).
Vec2 elbow_position(const Arm& arm, double alpha);
/// Position of the fiber (eq. 1).
Vec2 fiber_position(const Arm& arm, const JointPose& pose);

/// How far outside the patrol annulus inverse_kinematics still answers with the nearest pose: a
/// target on the annulus' edge, in a file rounded to the micrometre, is reachable.
constexpr double kReachSlackMm = 0.1;

/// Is `target` inside the patrol annulus (within `slack_mm`)?
bool reachable(const Arm& arm, const Vec2& target, double slack_mm = 1e-9);

/// The pose with the given parity that puts the fiber on `target` within the arm's hard stops;
/// of the alpha values that differ by whole turns, the one closest to `near_alpha`. Empty when
/// the target is outside the annulus by more than kReachSlackMm (within it, the nearest pose:
/// the arm fully extended or folded) or the pose is outside the hard stops.
std::optional<JointPose> inverse_kinematics(const Arm& arm, const Vec2& target, Parity parity,
                                            double near_alpha);

/// Is `pose` inside the arm's keep-out (false for an arm without one)?
bool in_keep_out(const Arm& arm, const JointPose& pose);

/// Does the linear move from `a` to `b` stay out of the arm's keep-out? Checked at `b` and at
/// kKeepOutSamples evenly spaced poses between: the rule is an instrument's own table of angles,
/// not a shape, and a planner step turns a joint by a degree or two. From a pose already inside
/// (a measured one), only a move that folds the arm (beta not decreasing) is allowed.
constexpr int kKeepOutSamples = 8;
bool keep_out_clear(const Arm& arm, const JointPose& a, const JointPose& b);

/// Seconds a positioner needs alone at full speed on each axis to go from `from` to `to`.
double move_time(const Arm& arm, const JointPose& from, const JointPose& to);

}  // namespace fibertwin
