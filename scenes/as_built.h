// Positioners as they were built (issue 13, item 3): how each unit differs from the one the
// planner plans for. The planner plans the nominal units; the twin replays the nominal plan on
// these, so `validate --as-built` answers whether a move survives the real positioners.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenes/scene.h"

namespace fibertwin {

/// One unit's build, relative to the scene's arm of the same index.
struct UnitBuild {
  Vec2 base_offset = Vec2::Zero();  ///< mm
  double alpha_length_delta_mm = 0, beta_length_delta_mm = 0;
  /// rad: the joint's true angle less the angle its controller believes (its zero's error).
  double alpha_offset = 0, beta_offset = 0;
  /// rad: the full play of the gear train; the output lags a reversal by up to this much.
  double alpha_backlash = 0, beta_backlash = 0;
  bool operator==(const UnitBuild&) const = default;
  /// Adds `other`'s deviations to these (a listed build on top of a measured one).
  UnitBuild& operator+=(const UnitBuild& other);
};

/// Every unit of a scene as built, index-aligned with scene.arms.
struct Build {
  std::vector<UnitBuild> units;
  /// Every unit exactly nominal.
  bool nominal() const;
};

/// Every unit of `scene` built to nominal.
Build nominal_build(const Scene& scene);

/// Reads an as-built CSV (docs/formats.md, "As-built units"): `id` and any of `dx_mm`, `dy_mm`,
/// `alpha_length_delta_mm`, `beta_length_delta_mm`, `alpha_offset_deg`, `beta_offset_deg`,
/// `alpha_backlash_deg`, `beta_backlash_deg` (an empty cell: 0); units not listed are nominal.
/// InputError naming the file, line and column on an unknown or repeated id, a fixed obstacle,
/// or a value beyond 1 mm, 2 degrees or a negative backlash.
Build read_build(const std::string& path, const Scene& scene);

/// The build a measured layout describes (the bases, orients and arm lengths of a calibration,
/// DESI's among them), unit by unit against `scene`, matched by id: a unit the layout lacks is
/// nominal; a turned mounting is a zero error of alpha. InputError as read_build's.
Build build_from_layout(const Layout& measured, const Scene& scene);

/// `base` with each unit's draws from `spread` added: a pure function of (seed, trial, the
/// unit's layout id), so a trial draws the same build whatever else runs beside it. Fixed
/// obstacles and disabled units are drawn too (they were built as well).
Build sample_build(const Scene& scene, const Build& base, const BuildSpread& spread, uint64_t seed,
                   long trial);

/// The scene's arms as built: bases and lengths moved (the joint zeros and the play are the
/// controller's business, not the arm's shape).
std::vector<Arm> built_arms(const Scene& scene, const Build& build);

}  // namespace fibertwin
