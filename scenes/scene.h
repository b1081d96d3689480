// Focal-plane layouts and target fields (design.md §2): what a move is planned on.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "models/kinematics.h"

namespace fibertwin {

/// Per-unit overrides of the model's arm (layout columns `alpha_length_mm`, `beta_length_mm`,
/// `alpha_min_deg`, `alpha_max_deg`, `beta_min_deg`, `beta_max_deg`); empty = the model's value.
/// Lengths in mm, angles in rad (fibertwin's convention, design.md §1).
struct ArmOverrides {
  std::optional<double> alpha_length, beta_length;
  std::optional<double> alpha_min, alpha_max, beta_min, beta_max;
};

/// One mounted positioner of a layout.
struct LayoutEntry {
  int id = 0;
  Vec2 base = Vec2::Zero();        ///< mm
  std::optional<JointPose> start;  ///< start pose; empty = the model's datum
  double orient = 0;               ///< rad, added to alpha
  bool enabled = true;             ///< a disabled positioner never moves and is an obstacle
  ArmOverrides arm;                ///< measured per-unit geometry, applied by make_scene
  /// mm: not a positioner but a fixed round obstacle of this radius (a fiducial, a camera), on
  /// every layer; it is never enabled and has no arm (Arm::fixed_radius).
  std::optional<double> obstacle_radius;
  /// Its rule near a fixed obstacle (layout columns `keep_out_from_deg`, `keep_out_to_deg`,
  /// `keep_out_beta_min_deg`, all three or none), Arm::keep_out.
  std::optional<KeepOut> keep_out;
  long line = 0;  ///< source line, for messages
};

struct Layout {
  std::string origin;  ///< the file it came from, for messages
  std::vector<LayoutEntry> positioners;
};

struct Target {
  int id = 0;
  Vec2 position = Vec2::Zero();
  std::optional<Parity> parity;  ///< empty: the planner chooses
  double priority = 0;           ///< larger moves first where priorities are used
  long line = 0;
};

struct TargetSet {
  std::string origin;
  std::vector<Target> targets;
};

/// An invalid part of the input left out of the plan by `--skip-invalid`, for the report.
struct Skipped {
  int id = 0;          ///< positioner id
  std::string what;    ///< "target" or "positioner"
  std::string reason;  ///< "outside the patrol annulus (misses by 1.2 mm)", ...
  std::string where;   ///< `file:line`
};

/// A layout with a model: per-positioner arms and start poses, ready for planning and checks.
struct Scene {
  Model model;
  Layout layout;
  TargetSet targets;
  std::vector<Arm> arms;         ///< index-aligned with layout.positioners
  std::vector<JointPose> start;  ///< index-aligned
  std::vector<int> target_of;    ///< per positioner: index into targets.targets, or -1
  std::string name;              ///< a short name for reports and overlays
  std::vector<Skipped> skipped;  ///< what make_scene and make_plannable left out (--skip-invalid)
  /// Pairs of (disabled) positioners, by index, whose start poses already touch and were
  /// accepted by --skip-invalid: neither moves, so the planner leaves the pair out.
  std::vector<std::pair<int, int>> accepted_start_contacts;
};

/// The arm of layout entry `e` as make_scene mounts it: the model's arm at its base and orient,
/// with its measured geometry (ArmOverrides), its keep-out, or as a fixed obstacle. Throws
/// InputError naming `origin` and the entry's line on a non-positive length or an empty range.
Arm layout_arm(const Model& model, const LayoutEntry& e, const std::string& origin);

/// Reads a layout CSV (`id,x_mm,y_mm` and optional `alpha_deg,beta_deg,orient_deg,enabled`, the
/// ArmOverrides columns, `obstacle_radius_mm` and the keep-out columns).
Layout read_layout(const std::string& path);
/// Reads a target CSV (`id,x_mm,y_mm` and optional `parity,priority`).
TargetSet read_targets(const std::string& path);

/// Writes a layout or targets as CSV, atomically.
void write_layout(const std::string& path, const Layout& layout);
void write_targets(const std::string& path, const TargetSet& targets);

/// Joins model, layout and targets: checks ids (unknown or duplicate), the layout's units, start
/// poses against the joint ranges, each target against its positioner's patrol annulus, and
/// targets closer than the minimum fiber separation; throws InputError naming the file and line
/// (ExitCode::kInvalidScene for a readable but unplannable scene). With `skip_invalid`, what can
/// be left out is (a bad start pose disables the positioner; a bad target is dropped) and listed
/// in Scene::skipped; duplicate ids and wrong units still throw.
Scene make_scene(Model model, Layout layout, TargetSet targets, std::string name = "",
                 bool skip_invalid = false);

/// Reads a layout in any format fibertwin knows (docs/formats.md): a MOONS PAF configuration
/// (`.cfg`); an SDSS-V `positionerTable.csv` (joined with `wokCoords.csv` and
/// `fiducialCoords.csv` beside it); a DESI `fp-metrology.csv`, optionally followed by
/// `+calib.csv` for the per-unit calibration; otherwise a fibertwin layout CSV.
Layout read_any_layout(const std::string& path, const Model& model);

/// The files of a '+'-joined list ("a.csv+b.csv" -> {"a.csv", "b.csv"}), as read_any_layout
/// takes a layout with its calibration files; empty parts are kept.
std::vector<std::string> split_joined_paths(const std::string& joined);
/// Reads targets in any format: CSV; a Yanny `.par` (an SDSS-V confSummary, or a plug plate
/// mapped onto the robots, which needs `model`); or a MOONS target file (matched by position).
TargetSet read_any_targets(const std::string& path, const Layout& layout,
                           const Model* model = nullptr);

}  // namespace fibertwin
