// Importer for the Subaru PFS focal plane (pfs_utils' `grandfibermap.txt` and fiducials,
// pfs_instdata's measured fiducials and black dots), read in place.
#pragma once

#include <string>

#include "scenes/scene.h"

namespace fibertwin {

/// Radius of a PFS fiducial as a fixed obstacle, mm. Assumed: no file here gives its size, but
/// cobraInterference_20260731.csv lets a cobra's fiber tip come within 2.01 mm of a fiducial's
/// centre, so with the cobra link radius of 1.0 mm (the pfs model) a fiducial is at most 1.0 mm.
constexpr double kPfsFiducialRadiusMm = 1.0;

/// Fiducial ids follow the cobras': 100000 + the fiducial's number (as for SDSS-V).
constexpr int kPfsFiducialIdBase = 100000;

/// Reads the cobras of `grandfibermap.txt` (id = `cob`, base = `x`, `y`; rows whose `cob` is
/// "-" are engineering fibres or empty holes and are left out) and every fiducial as a fixed
/// obstacle of kPfsFiducialRadiusMm, at the nominal position of `fiducials.txt` beside the
/// fibermap. Each of `extra`, told apart by its columns: a pfs_instdata `fiducial_positions_*.csv`
/// (the measured positions, where it gives them) or a `cobraInterference_*.csv` (each listed
/// cobra's keep-out: theta window [theta_limit_1, theta_limit_2], beta_min = 180° −
/// max_phi_angle, PFS's phi being measured from the folded arm). Errors name file, line, column.
Layout read_pfs_layout(const std::string& fibermap, const std::vector<std::string>& extra);

/// One black dot: the cobra it belongs to (`spotId`) and its centre, mm.
struct BlackDot {
  int id = 0;
  Vec2 center = Vec2::Zero();
};

/// Reads `black_dots_mm-*.csv` (`spotId`, `x`, `y`, `r`); errors name the file, line and column.
std::vector<BlackDot> read_black_dots(const std::string& path);

/// Every enabled cobra of `layout` without a target in `targets` gets its dot's centre as target,
/// at the lowest priority of the set less one: a cobra parked there hides its fiber. (A random
/// field parks them itself, before its targets are drawn: FieldOptions::parking.) A cobra whose
/// dot no pose within its hard stops and out of its keep-out reaches is not parked: it is listed
/// in `unparked` (if given), and holds where it starts.
TargetSet park_behind_dots(const std::vector<BlackDot>& dots, const Model& model,
                           const Layout& layout, TargetSet targets,
                           std::vector<Skipped>* unparked = nullptr);

/// True for a path that names a PFS fibermap (`.../grandfibermap.txt`).
bool is_pfs_fibermap(const std::string& path);

}  // namespace fibertwin
