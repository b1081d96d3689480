// A positioner's 3-D bodies (issue 13, item 1): the links the twin builds its world from and the
// renderer can draw, as convex hulls and vertical cylinders at their real heights. A model may
// state them (its `bodies`); the planner never reads them: it plans against the reference
// envelope, and `body_cover` says whether that envelope contains them.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace fibertwin {

/// What a link moves with. base: the positioner's fixed body (x along its orient). alpha: origin
/// on the alpha axis, x along the alpha arm. beta: origin on the beta axis (the elbow), x along
/// the beta arm towards the fiber. z up from the focal plate; all in mm.
enum class BodyFrame { kBase, kAlpha, kBeta };

/// "base", "alpha" or "beta", as model files name the frames.
const char* body_frame_name(BodyFrame frame);

struct BodyShape {
  enum class Kind { kHull, kCylinder } kind = Kind::kHull;
  std::vector<Eigen::Vector3d> points;  ///< kHull: the hull's points (a box is its 8 corners)
  Eigen::Vector2d center{0, 0};         ///< kCylinder: its vertical axis
  double radius = 0, z_min = 0, z_max = 0;
};

struct BodyLink {
  std::string name;  ///< "alpha_arm", "beta_arm", "fiber_holder", ...: named in contacts
  BodyFrame frame = BodyFrame::kBase;
  std::string source;  ///< where its dimensions come from
  std::vector<BodyShape> shapes;
};

/// Points whose convex hull is the shape, in its link's frame: a hull's points, a cylinder's
/// two rims sampled at `rim_points` each. `rim_error_mm` (optional) receives how far the true
/// rim can lie beyond the samples' polygon.
std::vector<Eigen::Vector3d> shape_points(const BodyShape& shape, int rim_points = 720,
                                          double* rim_error_mm = nullptr);

struct Model;

/// Where one shape lies against the model's reference envelope. Its zone is the layer whose
/// height band it lies in and whose capsule it must lie inside, "base" below every layer (it must
/// then stay within half a pitch of its positioner's axis whatever the joints, so it can only
/// meet another unit's base-zone parts, and never does), or empty when it is in no zone: it
/// spans a gap between the bands or reaches above them.
struct ShapeCover {
  size_t link = 0, shape = 0;  ///< indices into Model::bodies and its shapes
  std::string zone;
  /// How far its furthest point lies outside the zone (<= 0: contained). For a shape in no
  /// zone, the height it lies outside every band.
  double excess_mm = 0;
  bool contained() const { return !zone.empty() && excess_mm <= 0; }
};

/// Every shape of `model.bodies` against the envelope: a plan clear of the envelope by `check` is
/// clear of every contained shape. Convex shapes in convex zones: the furthest point is a
/// vertex, so hulls are exact and cylinders are bounded by their sampled rims.
std::vector<ShapeCover> body_cover(const Model& model);

/// The shapes body_cover does not find contained, named "<link> shape <k>": a plan clear of the
/// envelope is not proved clear of them. Empty for a model without bodies or with all held.
std::vector<std::string> bodies_outside_envelope(const Model& model);

/// The model with one more layer for each gap between its layers' height bands that its
/// beta-frame shapes span (MOONS's curve from the lower layer's height to the upper's): a capsule
/// on the arm's axis holding every such shape's part at those heights, `margin_mm` wider than
/// they are, in the gap's band, named after the link ("beta_arm_z6_7"). Planned and checked with
/// it, a move is clear of every body, which body_cover then proves (`--guard-bodies`). Throws
/// InputError when a shape would still lie outside: a part beyond its own band's capsule, or of
/// a base or alpha link, cannot be held by a layer on the beta arm.
Model with_body_layers(const Model& model, double margin_mm = 0.05);

}  // namespace fibertwin
