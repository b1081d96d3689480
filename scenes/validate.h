// Scene checks beyond what one row can show: a layout in the wrong units, targets closer than the
// model's minimum fiber separation (make_scene runs these), and what only a plan cannot take:
// start poses that already touch and targets beyond the hard stops (make_plannable). With
// `--skip-invalid` both leave such parts out and list them in Scene::skipped; this layer alone
// keeps that list.
#pragma once

#include <string>
#include <utility>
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

/// The smallest reference-envelope clearance, over the model's layers, of positioners i and j at
/// the given poses (< 0: they touch).
double pose_clearance(const Scene& scene, size_t i, const JointPose& pose_i, size_t j,
                      const JointPose& pose_j);

/// Whether units i and j (layout indices, either order) are a start contact --skip-invalid
/// accepted (Scene::accepted_start_contacts).
bool accepted_start_contact(const Scene& scene, int i, int j);

/// The neighbour pairs (layout indices, first < second) whose start poses already touch, except
/// those in Scene::accepted_start_contacts; sorted.
std::vector<std::pair<int, int>> start_collisions(const Scene& scene);

/// The joint poses that put positioner i's fiber on its target, one per allowed parity (the
/// target's own, or both), within the hard stops and out of its keep-out; none for a unit without
/// a target.
std::vector<JointPose> target_poses(const Scene& scene, size_t i);

/// Makes `scene` one a plan can start from: without `skip_invalid`, throws InputError
/// (ExitCode::kInvalidScene) naming the file and line of the first pair of start poses that
/// touch, or of the targets no allowed parity reaches within the hard stops. With it, both units
/// of such a pair are disabled (their contact accepted: neither is ever commanded) and such
/// targets dropped, each listed in Scene::skipped.
void make_plannable(Scene& scene, bool skip_invalid);

}  // namespace fibertwin
