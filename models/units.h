// Units shared by every library: degrees and radians, and the angle grid of the trajectory file.
// Angles are radians in memory and degrees in every file and report.
#pragma once

#include <cmath>
#include <numbers>

namespace fibertwin {

/// Radians per degree: `30 * kRadPerDeg` is 30° in radians, `a / kRadPerDeg` is `a` in degrees.
inline constexpr double kRadPerDeg = std::numbers::pi / 180.0;
/// Degrees per radian.
inline constexpr double kDegPerRad = 180.0 / std::numbers::pi;
/// The angle grid of the trajectory file, 1e-6 degree, in radians.
inline constexpr double kAngleGridRad = kRadPerDeg * 1e-6;

/// Rounds an angle (rad) to the file's grid, so that what a planner checks is exactly what the
/// file will hold and what a reader gets back.
inline double quantize_angle(double radians) {
  const double deg = std::round(radians / kRadPerDeg * 1e6) / 1e6;
  return deg * kRadPerDeg;
}

}  // namespace fibertwin
