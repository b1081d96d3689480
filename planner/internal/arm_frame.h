// Per-step frames of every positioner (ArmFrame, models/envelope.h), computed once per step and
// shared by the repulsion and the guard.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <vector>

#include "models/envelope.h"

namespace fibertwin {

/// Frames of every positioner at `poses` (parallel over positioners).
void arm_frames(const std::vector<Arm>& arms, const std::vector<JointPose>& poses, int threads,
                std::vector<ArmFrame>& out);

}  // namespace fibertwin
