// An instrument model: the positioner kinematics, joint limits, speeds and collision envelope
// shared by every positioner of one instrument. Immutable once loaded.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "models/bodies.h"
#include "models/drive.h"

namespace fibertwin {

/// One capsule of the reference collision envelope, along the beta arm.
struct EnvelopeLayer {
  std::string name;  ///< "upper" (fiber holder), "lower" (beta arm body), ...
  double s0_mm = 0;  ///< start of the capsule axis, from the beta joint along the arm
  double s1_mm = 0;  ///< end of the capsule axis
  double radius_mm = 0;
  double z_min_mm = 0;  ///< height band of the layer, for the twin and the renderer
  double z_max_mm = 0;
};

/// Limits of one joint, in radians and radians per second (fibertwin's convention).
struct JointLimits {
  double min = 0, max = 0;  ///< hard stops
  double datum = 0;         ///< the default (start) angle
  double max_speed = 0;     ///< > 0
  double min_speed = 0;     ///< 0 when the motor has none
};

/// How far built units stray from the model (issue 13, as-built units): the spread the twin's
/// Monte Carlo draws each unit's build from. Normal draws of these standard deviations (cut at
/// four), and a backlash drawn evenly in [0, max]. All zero: every unit built to nominal.
struct BuildSpread {
  double alpha_length_sd_mm = 0, beta_length_sd_mm = 0;
  double base_sd_mm = 0;                                 ///< per focal-plane axis
  double alpha_offset_sd = 0, beta_offset_sd = 0;        ///< rad: the error of each joint's zero
  double alpha_backlash_max = 0, beta_backlash_max = 0;  ///< rad, the full play
};

/// How a joint's drive follows a change of its velocity command (issue 13, item 4): the
/// twin's motors under `--dynamics`.
struct JointDynamics {
  double max_acceleration = 0;  ///< rad/s²; 0: unlimited
  double time_constant_s = 0;   ///< of a first-order response; 0: immediate
  /// rad: the motor's step, from the driver's steps per turn (a `segments` drive rule set): the
  /// joint stands on whole steps from where it started. 0: it moves continuously.
  double step = 0;
};
struct DriveDynamics {
  JointDynamics alpha, beta;
};

/// An instrument model. Angles follow design.md §1: alpha from the focal-plane x axis (plus the
/// positioner's orient), beta relative to the alpha arm, 0 = extended, 180° = folded.
struct Model {
  std::string name;
  std::string description;
  double alpha_length_mm = 0;  ///< l1
  double beta_length_mm = 0;   ///< l2, beta joint to fiber
  JointLimits alpha, beta;
  /// Instrument angle = sign · (fibertwin angle - offset), per joint, stated in the model file.
  double instrument_alpha_offset_deg = 0;
  double instrument_beta_offset_deg = 0;
  double instrument_alpha_sign = 1;
  double instrument_beta_sign = 1;
  double max_relative_speed_change = 0;  ///< per step, 0 when unlimited
  double positioning_tolerance_mm = 0;
  double min_fiber_separation_mm = 0;
  double pitch_mm = 0;                ///< nominal hex pitch, for the layout generator
  std::vector<EnvelopeLayer> layers;  ///< the reference envelope, one capsule per layer
  /// The driver's waveform rules (`plan --drive`, `fibertwin export`); empty when not known.
  std::optional<DriveRules> drive;
  /// The spread of its units as built (`validate --trials`); empty when the model states none.
  std::optional<BuildSpread> as_built;
  /// Its drives' response (`validate --dynamics`, `twin --dynamics`); empty when not stated.
  std::optional<DriveDynamics> dynamics;
  /// Its 3-D bodies (`validate --bodies`); empty when the model states none.
  std::vector<BodyLink> bodies;

  /// Largest distance from the base that any envelope capsule can reach.
  double reach_mm() const;
  /// The same for an arm of its own alpha length (a unit with measured geometry).
  double reach_mm(double alpha_length) const;
  /// Inner and outer radius of the patrol annulus of the fiber.
  double patrol_inner_mm() const;
  double patrol_outer_mm() const;
};

/// Names of the models compiled into the binary ("moons", "desi", "pfs", "sdssv").
std::vector<std::string> builtin_model_names();

/// Loads a built-in model by name, or a model JSON file by path. Unknown keys, missing keys,
/// bad numbers and inconsistent limits throw InputError naming the file and the key.
Model load_model(const std::string& name_or_path);

/// Parses model JSON text; `origin` names the file in error messages.
Model parse_model(const std::string& json_text, const std::string& origin);

/// Reads a build spread file (docs/formats.md, "As-built units"): `format`
/// "fibertwin-build-spread/1", `sources`, and an `as_built` object as a model file has it.
BuildSpread load_build_spread(const std::string& path);

}  // namespace fibertwin
