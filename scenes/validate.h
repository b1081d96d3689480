// Scene checks beyond what one row can show: a layout in the wrong units, and targets closer
// than the model's minimum fiber separation. make_scene runs them; they are public so that
// tools and tests can list problems without building a scene.
#pragma once

#include <string>
#include <vector>

#include "scenes/scene.h"

namespace fibertwin {

/// Throws InputError (ExitCode::kInvalidScene) when the layout's bases cannot be in mm for
/// `model`: the median nearest-neighbour spacing is below a tenth of the model's pitch (a layout
/// in metres has spacings ~1000 times too small), with a hint to convert.
void check_layout_units(const Layout& layout, const Model& model);

/// Two targets closer than the minimum fiber separation.
struct CloseTargets {
  size_t a = 0, b = 0;  ///< indices into TargetSet::targets, a < b
  double distance_mm = 0;
};

/// Every pair of targets closer than `min_separation_mm`, sorted by (a, b). O(n log n) on
/// spread-out fields.
std::vector<CloseTargets> close_targets(const TargetSet& targets, double min_separation_mm);

/// The message listing `pairs` (ids, distance, lines), at most `max_listed` of them.
std::string describe_close_targets(const TargetSet& targets, const std::vector<CloseTargets>& pairs,
                                   double min_separation_mm, size_t max_listed = 10);

}  // namespace fibertwin
