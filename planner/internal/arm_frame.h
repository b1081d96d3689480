// Per-step trigonometry of every positioner, computed once and shared by the repulsion and the
// guard (measured: sin/cos was 42% of planning time when each pair recomputed it).
#pragma once

#include <cmath>
#include <vector>

#include "models/envelope.h"

namespace fibertwin {

struct ArmFrame {
  Vec2 alpha_dir;  ///< unit vector of the alpha arm
  Vec2 beta_dir;   ///< unit vector of the beta arm
  Vec2 elbow;      ///< the beta joint
};

inline ArmFrame arm_frame(const Arm& arm, const JointPose& pose) {
  const double a = arm.orient + pose.alpha, phi = a + pose.beta;
  ArmFrame f;
  f.alpha_dir = Vec2(std::cos(a), std::sin(a));
  f.beta_dir = Vec2(std::cos(phi), std::sin(phi));
  f.elbow = arm.base + arm.l1 * f.alpha_dir;
  return f;
}

/// The layer's capsule; identical, bit for bit, to layer_capsule() for the same pose.
inline Capsule frame_capsule(const ArmFrame& f, const EnvelopeLayer& layer) {
  return {f.elbow + layer.s0_mm * f.beta_dir, f.elbow + layer.s1_mm * f.beta_dir, layer.radius_mm};
}

/// Frames of every positioner at `poses` (parallel over positioners).
void arm_frames(const std::vector<Arm>& arms, const std::vector<JointPose>& poses, int threads,
                std::vector<ArmFrame>& out);

}  // namespace fibertwin
