#include "planner/internal/zones.h"

#include <algorithm>
#include <cmath>

#include "planner/parallel.h"

namespace fibertwin {

void containing_ellipse(double h, double r, double* semi_major, double* semi_minor) {
  // For each semi-major A, the least semi-minor B that holds the end circle (centre h, radius
  // r) inside; the capsule is inside when both end circles are (convexity). Minimise A·B.
  double best_a = h + r, best_b = 1e300;
  for (int k = 1; k <= 400; ++k) {
    const double a = (h + r) * (1.0 + 2.0 * k / 400.0);
    double b2 = r * r;
    for (int m = 0; m <= 360; ++m) {
      const double t = m * (3.14159265358979323846 / 360.0);
      const double x = h + r * std::cos(t), y = r * std::sin(t);
      const double rest = 1.0 - (x * x) / (a * a);
      if (rest <= 0) {
        b2 = 1e300;
        break;
      }
      b2 = std::max(b2, y * y / rest);
    }
    const double b = std::sqrt(b2) * (1.0 + 1e-6);
    if (a * b < best_a * best_b) best_a = a, best_b = b;
  }
  *semi_major = best_a;
  *semi_minor = best_b;
}

namespace {

struct ZoneFrame {
  Vec2 center;            // zone centre
  Vec2 d_alpha;           // d centre / d alpha
  Vec2 d_beta;            // d centre / d beta
  Eigen::Matrix2d shape;  // Σ = R diag(A², B²) Rᵀ
};

ZoneFrame frame(const Arm& arm, const ArmFrame& af, const Zone& zone) {
  const Vec2& ua = af.alpha_dir;
  const Vec2& u = af.beta_dir;
  const Vec2 ua_perp(-ua.y(), ua.x()), u_perp(-u.y(), u.x());
  ZoneFrame f;
  if (af.fixed_radius >= 0) {  // a fixed obstacle: its own disc, which never moves
    f.center = af.elbow;
    f.d_alpha = f.d_beta = Vec2::Zero();
    f.shape = af.fixed_radius * af.fixed_radius * Eigen::Matrix2d::Identity();
    return f;
  }
  f.center = af.elbow + zone.center_s_mm * u;
  f.d_beta = zone.center_s_mm * u_perp;
  f.d_alpha = arm.l1 * ua_perp + f.d_beta;
  const double A2 = zone.semi_major_mm * zone.semi_major_mm,
               B2 = zone.semi_minor_mm * zone.semi_minor_mm;
  f.shape = B2 * Eigen::Matrix2d::Identity() + (A2 - B2) * (u * u.transpose());
  return f;
}

// M Δ for the symmetric 2×2 Σ, without a general inverse.
Vec2 solve_sym(const Eigen::Matrix2d& s, const Vec2& d) {
  const double det = s(0, 0) * s(1, 1) - s(0, 1) * s(0, 1);
  return Vec2(s(1, 1) * d.x() - s(0, 1) * d.y(), s(0, 0) * d.y() - s(0, 1) * d.x()) / det;
}

}  // namespace

std::vector<Zone> make_zones(const Model& model, double margin_mm) {
  std::vector<Zone> zones;
  for (const EnvelopeLayer& layer : model.layers) {
    Zone z;
    z.center_s_mm = 0.5 * (layer.s0_mm + layer.s1_mm);
    const double h = 0.5 * (layer.s1_mm - layer.s0_mm);
    containing_ellipse(h, layer.radius_mm + margin_mm, &z.semi_major_mm, &z.semi_minor_mm);
    // Disjoint capsules have centres at least 2r apart; Σ's largest eigenvalue is at most 4A².
    z.singular = 0.999 * layer.radius_mm / z.semi_major_mm;
    zones.push_back(z);
  }
  return zones;
}

double weighted_distance_sq(const Arm& arm_i, const ArmFrame& frame_i, const Arm& arm_j,
                            const ArmFrame& frame_j, const Zone& zone) {
  const ZoneFrame fi = frame(arm_i, frame_i, zone), fj = frame(arm_j, frame_j, zone);
  const Eigen::Matrix2d sigma = 2.0 * (fi.shape + fj.shape);
  const Vec2 delta = fi.center - fj.center;
  return delta.dot(solve_sym(sigma, delta));
}

WeightedDistance weighted_distance_with_gradient(const Arm& arm_i, const ArmFrame& frame_i,
                                                 const Arm& arm_j, const ArmFrame& frame_j,
                                                 const Zone& zone) {
  const ZoneFrame fi = frame(arm_i, frame_i, zone), fj = frame(arm_j, frame_j, zone);
  const Eigen::Matrix2d sigma = 2.0 * (fi.shape + fj.shape);
  const Vec2 delta = fi.center - fj.center;
  const Vec2 m = solve_sym(sigma, delta);  // M Δ
  WeightedDistance w;
  w.x2 = delta.dot(m);
  // dy = 2 m·dΔ − mᵀ dΣ m, with dΣ_k/dφ_k = JΣ_k − Σ_kJ, so that mᵀ(2 dΣ_k/dφ)m = −4 (Jm)·(Σ_k m).
  const Vec2 jm(-m.y(), m.x());
  const double turn_i = 4.0 * jm.dot(fi.shape * m), turn_j = 4.0 * jm.dot(fj.shape * m);
  w.grad[0] = 2.0 * m.dot(fi.d_alpha) + turn_i;
  w.grad[1] = 2.0 * m.dot(fi.d_beta) + turn_i;
  w.grad[2] = -2.0 * m.dot(fj.d_alpha) + turn_j;
  w.grad[3] = -2.0 * m.dot(fj.d_beta) + turn_j;
  return w;
}

double weighted_distance_sq(const Arm& arm_i, const JointPose& pose_i, const Arm& arm_j,
                            const JointPose& pose_j, const Zone& zone) {
  return weighted_distance_sq(arm_i, arm_frame(arm_i, pose_i), arm_j, arm_frame(arm_j, pose_j),
                              zone);
}

WeightedDistance weighted_distance_with_gradient(const Arm& arm_i, const JointPose& pose_i,
                                                 const Arm& arm_j, const JointPose& pose_j,
                                                 const Zone& zone) {
  return weighted_distance_with_gradient(arm_i, arm_frame(arm_i, pose_i), arm_j,
                                         arm_frame(arm_j, pose_j), zone);
}

void arm_frames(const std::vector<Arm>& arms, const std::vector<JointPose>& poses, int threads,
                std::vector<ArmFrame>& out) {
  out.resize(arms.size());
  const long n = static_cast<long>(arms.size());
  parallel_for(threads, n, 512, [&](long i) { out[i] = arm_frame(arms[i], poses[i]); });
}

double obstacle_singular(const Zone& zone, const EnvelopeLayer& layer, double fixed_radius) {
  // Disjoint, the capsule's axis (and so the zone's centre on it) is at least r + R from the
  // disc's centre, and Σ_i + R²·I has no eigenvalue above A² + R².
  const double a = zone.semi_major_mm, r = fixed_radius;
  return 0.999 * (layer.radius_mm + r) / std::sqrt(2.0 * (a * a + r * r));
}

void repulsion(double x2, double avoid, double singular, double* value, double* slope) {
  const double D2 = avoid * avoid, d2 = singular * singular;
  if (x2 >= D2 || D2 <= d2) {
    *value = 0;
    *slope = 0;
    return;
  }
  const double y = std::max(x2, d2 * (1.0 + 1e-9) + 1e-12);
  const double g = (y - D2) / (y - d2);
  *value = g * g;
  *slope = 2.0 * g * (D2 - d2) / ((y - d2) * (y - d2));
}

}  // namespace fibertwin
