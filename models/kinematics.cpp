#include "models/kinematics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fibertwin {

namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;

Vec2 unit(double angle) {
  return Vec2(std::cos(angle), std::sin(angle));
}

// Of the angles `angle + k·2π` inside [lo, hi], the one closest to `near`; empty if none.
std::optional<double> wrap_into(double angle, double lo, double hi, double near) {
  std::optional<double> best;
  const double eps = 1e-12;
  double a = angle + kTwoPi * std::floor((lo - angle) / kTwoPi);
  for (; a <= hi + eps; a += kTwoPi) {
    if (a < lo - eps) continue;
    const double clamped = std::clamp(a, lo, hi);
    if (!best || std::abs(clamped - near) < std::abs(*best - near)) best = clamped;
  }
  return best;
}
}  // namespace

Arm make_arm(const Model& model, Vec2 base, double orient) {
  Arm arm;
  arm.base = base;
  arm.orient = orient;
  arm.l1 = model.alpha_length_mm;
  arm.l2 = model.beta_length_mm;
  arm.alpha = model.alpha;
  arm.beta = model.beta;
  return arm;
}

char parity_letter(Parity p) {
  return p == Parity::kR ? 'R' : 'L';
}

Parity parity_of(double beta) {
  return std::sin(beta) < 0 ? Parity::kL : Parity::kR;
}

Vec2 elbow_position(const Arm& arm, double alpha) {
  return arm.base + arm.l1 * unit(arm.orient + alpha);
}

Vec2 fiber_position(const Arm& arm, const JointPose& pose) {
  return elbow_position(arm, pose.alpha) + arm.l2 * unit(arm.orient + pose.alpha + pose.beta);
}

bool reachable(const Arm& arm, const Vec2& target, double slack_mm) {
  const double r = (target - arm.base).norm();
  return r >= std::abs(arm.l2 - arm.l1) - slack_mm && r <= arm.l1 + arm.l2 + slack_mm;
}

std::optional<JointPose> inverse_kinematics(const Arm& arm, const Vec2& target, Parity parity,
                                            double near_alpha) {
  const Vec2 d = target - arm.base;
  const double r2 = d.squaredNorm();
  if (!reachable(arm, target, kReachSlackMm)) return std::nullopt;
  double c = (r2 - arm.l1 * arm.l1 - arm.l2 * arm.l2) / (2 * arm.l1 * arm.l2);
  c = std::clamp(c, -1.0, 1.0);
  double beta = std::acos(c);  // in [0, π]: parity R
  if (parity == Parity::kL) beta = -beta;
  const double alpha = std::atan2(d.y(), d.x()) -
                       std::atan2(arm.l2 * std::sin(beta), arm.l1 + arm.l2 * std::cos(beta)) -
                       arm.orient;
  const std::optional<double> b = wrap_into(beta, arm.beta.min, arm.beta.max, beta);
  const std::optional<double> a = wrap_into(alpha, arm.alpha.min, arm.alpha.max, near_alpha);
  if (!a || !b) return std::nullopt;
  return JointPose{*a, *b};
}

double move_time(const Arm& arm, const JointPose& from, const JointPose& to) {
  return std::max(std::abs(to.alpha - from.alpha) / arm.alpha.max_speed,
                  std::abs(to.beta - from.beta) / arm.beta.max_speed);
}

namespace {
// Is the direction `angle` within [from, to], counter-clockwise, wrapping through 0?
bool within(double angle, double from, double to) {
  const auto wrap = [](double a) { return a - kTwoPi * std::floor(a / kTwoPi); };
  const double a = wrap(angle), lo = wrap(from), hi = wrap(to);
  return lo <= hi ? a >= lo && a <= hi : a >= lo || a <= hi;
}
}  // namespace

bool in_keep_out(const Arm& arm, const JointPose& pose) {
  if (!arm.keep_out) return false;
  const KeepOut& k = *arm.keep_out;
  if (!(pose.beta < k.beta_min)) return false;
  if (within(arm.orient + pose.alpha, k.from, k.to)) return true;
  const Vec2 tip = fiber_position(arm, pose) - arm.base;
  return tip.squaredNorm() > 0 && within(std::atan2(tip.y(), tip.x()), k.from, k.to);
}

bool keep_out_clear(const Arm& arm, const JointPose& a, const JointPose& b) {
  if (!arm.keep_out) return true;
  // Already inside (a measured pose in closed loop): only folding, the way out, is allowed.
  if (in_keep_out(arm, a)) return b.beta >= a.beta;
  for (int k = 1; k <= kKeepOutSamples + 1; ++k) {
    const double t = static_cast<double>(k) / (kKeepOutSamples + 1);
    if (in_keep_out(arm, {a.alpha + t * (b.alpha - a.alpha), a.beta + t * (b.beta - a.beta)}))
      return false;
  }
  return true;
}

}  // namespace fibertwin
