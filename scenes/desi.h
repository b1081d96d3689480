// Importer for the DESI focal plane (desimeter `fp-metrology.csv`, with the per-positioner
// calibration of fpoffline's `calib-*.csv`), read in place.
#pragma once

#include <string>

#include "scenes/scene.h"

namespace fibertwin {

/// Reads the POS rows of `fp-metrology.csv` (base = X_FP, Y_FP; id = LOCATION). With a
/// `calibration` CSV (may be ""), each location's newest row (by time_recorded) gives
/// alpha_length_mm = length_r1, beta_length_mm = length_r2, orient = offset_t, theta range
/// ±physical_range_t/2, phi range [185 − physical_range_p, 185] deg, and
/// device_classified_nonfunctional = True disables the unit (docs/formats.md).
Layout read_desi_layout(const std::string& metrology, const std::string& calibration);

}  // namespace fibertwin
