// Generated scenes: hex layouts and random target fields under the paper's assumptions. The
// tests, benchmarks and the demo all build their scenes here.
#pragma once

#include <cstdint>

#include "models/random.h"
#include "scenes/scene.h"

namespace fibertwin {

/// The `n` sites of a hex grid of the given pitch closest to the centre (one at the origin),
/// ids 1..n in order of distance, every positioner at the model's datum.
Layout hex_layout(int n, double pitch_mm);

struct FieldOptions {
  uint64_t seed = 1;
  double fill_fraction = 1.0;     ///< the share of positioners that get a target
  double min_separation_mm = -1;  ///< < 0: the model's minimum fiber separation
  bool open_parities = false;     ///< leave parities open instead of writing the clearing one
  int attempts = 50;              ///< draws per positioner before it is left without a target
  /// (id, spot): where unit id parks its fiber when it is not drawn for a target (the PFS black
  /// dots); it gets that spot as its target (priority -1), placed before every drawn target.
  std::vector<std::pair<int, Vec2>> parking;
};

/// A random field (paper §2): at most one target per enabled positioner (or its parking spot),
/// uniform in its patrol annulus, at least the minimum separation from every other target, and
/// (design.md §2) only with a parity whose final pose clears the final poses already placed, which
/// it writes.
TargetSet random_field(const Model& model, const Layout& layout, const FieldOptions& options);

}  // namespace fibertwin
