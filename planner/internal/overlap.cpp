#include "planner/internal/overlap.h"

#include <algorithm>

#include "models/envelope.h"

namespace fibertwin {

namespace {

JointPose at_sample(const Trajectory& t, long k, size_t i) {
  return t.pose(static_cast<size_t>(std::clamp(k, 0L, static_cast<long>(t.samples()) - 1)), i);
}

// Are the cross pairs clear with B delayed by `delay` samples, over the samples in which A
// still moves (after that, B was planned with A's positioners where they are)?
bool clear_with_delay(const Problem& p, const Trajectory& a, const Trajectory& b, long delay,
                      const std::vector<std::pair<int, int>>& cross) {
  const Scene& s = *p.scene;
  const double threshold = p.params.guard_clearance_mm;
  const long a_end = static_cast<long>(a.samples()) - 1;
  for (long k = delay; k < a_end; ++k) {
    for (const auto& [i, j] : cross) {
      const Motion mi{&s.arms[i], a.pose(k, i), a.pose(k + 1, i)};
      const Motion mj{&s.arms[j], at_sample(b, k - delay, j), at_sample(b, k + 1 - delay, j)};
      for (const EnvelopeLayer& layer : s.model.layers) {
        const double now = capsule_clearance(layer_capsule(*mi.arm, layer, mi.from),
                                             layer_capsule(*mj.arm, layer, mj.from));
        const double reach =
            sweep_bound(*mi.arm, layer, mi.to.alpha - mi.from.alpha, mi.to.beta - mi.from.beta) +
            sweep_bound(*mj.arm, layer, mj.to.alpha - mj.from.alpha, mj.to.beta - mj.from.beta);
        if (now - reach >= threshold) continue;
        const bool clear = p.params.async_guard ? swept_apart(mi, mj, layer, threshold)
                                                : swept_clear(mi, mj, layer, threshold);
        if (!clear) return false;
      }
    }
  }
  return true;
}

}  // namespace

Trajectory overlap(const Problem& p, const Trajectory& a, const std::vector<uint8_t>& in_a,
                   const Trajectory& b, double dt, long delay_step) {
  const size_t n = a.positioners;
  const long a_end = static_cast<long>(a.samples()) - 1;
  std::vector<std::pair<int, int>> cross;
  for (const auto& [i, j] : p.pairs)
    if (in_a[i] != in_a[j]) cross.emplace_back(in_a[i] ? i : j, in_a[i] ? j : i);
  long delay = 0;
  while (delay < a_end && !clear_with_delay(p, a, b, delay, cross))
    delay = std::min(a_end, delay + std::max(1L, delay_step));
  Trajectory out;
  out.positioners = n;
  const long samples = std::max(a_end + 1, delay + static_cast<long>(b.samples()));
  for (long k = 0; k < samples; ++k) {
    out.times.push_back(static_cast<double>(k) * dt);
    for (size_t i = 0; i < n; ++i) {
      const JointPose q = in_a[i] ? at_sample(a, k, i) : at_sample(b, k - delay, i);
      out.alpha.push_back(q.alpha);
      out.beta.push_back(q.beta);
    }
  }
  return out;
}

}  // namespace fibertwin
