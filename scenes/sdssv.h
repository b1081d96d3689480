// Importers for the SDSS-V focal plane (fps_calibrations / kaiju tables) and its target fields
// (jaeger configuration summaries and coordio plug plates, Yanny `.par`), read in place.
#pragma once

#include <string>

#include "scenes/scene.h"

namespace fibertwin {

/// Ids of fiducials in an SDSS-V layout: kSdssvFiducialId + their row in fiducialCoords.csv.
constexpr int kSdssvFiducialId = 100000;

/// A fiducial's radius as a fixed obstacle, mm: kaiju's own fiducial collision buffer (the
/// default `collisionBuffer` of `RobotGrid.addFiducial`, sdss/kaiju python/kaiju/robotGrid.py),
/// against which kaiju measures the robot's beta collision segment less its own buffer, as the
/// reference envelope here is measured against a disc.
constexpr double kSdssvFiducialRadiusMm = 1.5;

/// Reads `positionerTable.csv` joined on holeID with `wokCoords.csv` beside it: base =
/// (xWok, yWok) + dx·i + dy·j (the hole frame's unit vectors), orient = angle of i + alphaOffset,
/// alpha_length_mm = alphaArmLen, beta range [betaOffset, 180 + betaOffset] and the start pose
/// (0, 180 + betaOffset), so that commanded SDSS angles map to fibertwin's by adding the
/// offsets. The fiducials of `fiducialCoords.csv` (if present) are fixed obstacles of
/// kSdssvFiducialRadiusMm.
Layout read_sdssv_layout(const std::string& positioner_table);

/// Reads an SDSS-V target field from a Yanny file: a confSummary (FIBERMAP rows: the robot's
/// assigned BOSS or APOGEE fibre gives it a target at the configuration's alpha, beta, where
/// fibertwin's fibre is) or a plug plate (PLUGMAPOBJ rows with holeType OBJECT, xFocal,yFocal),
/// each hole given to the nearest free robot that reaches it, keeping the model's minimum
/// separation; holes nobody can take are dropped. Plug plates need `model`.
TargetSet read_sdssv_targets(const std::string& path, const Layout& layout, const Model* model);

}  // namespace fibertwin
