#include "planner/internal/guard.h"

#include <algorithm>
#include <cstdint>

#include "models/envelope.h"
#include "models/error.h"
#include "planner/internal/arm_frame.h"
#include "planner/parallel.h"
#include "scenes/trajectory.h"

namespace fibertwin {

namespace {

// Pair k's clearance on every layer, from the frames of its two members.
void measure_pair(const Problem& problem, const std::vector<ArmFrame>& frames, size_t k,
                  std::vector<double>& clearance) {
  const std::vector<EnvelopeLayer>& layers = problem.scene->model.layers;
  const auto [i, j] = problem.pairs[k];
  for (size_t l = 0; l < layers.size(); ++l)
    clearance[k * layers.size() + l] =
        capsule_clearance(frame_capsule(frames[i], layers[l]), frame_capsule(frames[j], layers[l]));
}

// Are the surfaces of capsules `a` and `b` of `layer` (of frames `fa`, `fb`) at least `by` apart,
// proved from their centres alone? A point of a capsule lies within half its length of its
// centre (a fixed obstacle's disc has none), so the surfaces are at least the centres' distance
// less both half lengths and radii. No square root: a third of a plan's time went to measuring
// pairs far apart.
bool centres_apart(const Capsule& a, const ArmFrame& fa, const Capsule& b, const ArmFrame& fb,
                   const EnvelopeLayer& layer, double by) {
  const double length = layer.s1_mm - layer.s0_mm;
  const double apart =
      by + 1e-6 +
      0.5 * ((fa.fixed_radius >= 0 ? 0 : length) + (fb.fixed_radius >= 0 ? 0 : length)) + a.radius +
      b.radius;
  return (0.5 * (a.a + a.b - b.a - b.b)).squaredNorm() >= apart * apart;
}

// Pair k's clearance on every layer, or where the capsules are proved kFarClearanceMm apart,
// that bound, flagged.
void bound_pair(const Problem& problem, const std::vector<ArmFrame>& frames, size_t k,
                std::vector<double>& clearance, std::vector<uint8_t>& far) {
  const std::vector<EnvelopeLayer>& layers = problem.scene->model.layers;
  const auto [i, j] = problem.pairs[k];
  for (size_t l = 0; l < layers.size(); ++l) {
    const Capsule a = frame_capsule(frames[i], layers[l]), b = frame_capsule(frames[j], layers[l]);
    const size_t x = k * layers.size() + l;
    far[x] = centres_apart(a, frames[i], b, frames[j], layers[l], kFarClearanceMm);
    clearance[x] = far[x] ? kFarClearanceMm : capsule_clearance(a, b);
  }
}

}  // namespace

double exact_pair_clearance(const Problem& problem, const std::vector<JointPose>& poses, size_t k,
                            size_t l) {
  const Scene& s = *problem.scene;
  const auto [i, j] = problem.pairs[k];
  return capsule_clearance(frame_capsule(arm_frame(s.arms[i], poses[i]), s.model.layers[l]),
                           frame_capsule(arm_frame(s.arms[j], poses[j]), s.model.layers[l]));
}

namespace {

// The guard's rule on one layer, from the two motions' capsules and sweeps.
bool layer_step_clear(const Problem& p, const EnvelopeLayer& layer, const Motion& a,
                      const ArmFrame& fa, const Capsule& ca, double sweep_a, const Motion& b,
                      const ArmFrame& fb, const Capsule& cb, double sweep_b) {
  const double threshold = p.params.guard_clearance_mm;
  const double sweep = sweep_a + sweep_b;  // pair_sweep_bound
  // Quickest proof: the centres apart by the threshold and the sweep (then the exact clearance
  // passes the quick proof below as well).
  if (centres_apart(ca, fa, cb, fb, layer, threshold + sweep)) return true;
  const double now = capsule_clearance(ca, cb);
  if (now < threshold) return false;
  // Quick proof first: the clearance now less how far the two capsules can come closer.
  if (now - sweep >= threshold) return true;
  return p.params.async_guard
             ? swept_apart(a, b, layer, threshold)
             : swept_clear(a, b, layer, threshold, KnownCapsules{&ca, nullptr, &cb, nullptr});
}

double motion_sweep(const Motion& m, const EnvelopeLayer& layer) {
  return sweep_bound(*m.arm, layer, m.to.alpha - m.from.alpha, m.to.beta - m.from.beta);
}

}  // namespace

bool pair_step_clear(const Problem& p, const Motion& a, const ArmFrame& fa, const Motion& b,
                     const ArmFrame& fb) {
  for (const EnvelopeLayer& layer : p.scene->model.layers)
    if (!layer_step_clear(p, layer, a, fa, frame_capsule(fa, layer), motion_sweep(a, layer), b, fb,
                          frame_capsule(fb, layer), motion_sweep(b, layer)))
      return false;
  return true;
}

bool pair_step_clear(const Problem& p, const Motion& a, const ArmFrame& fa, MotionShape sa,
                     const Motion& b, const ArmFrame& fb, MotionShape sb) {
  const std::vector<EnvelopeLayer>& layers = p.scene->model.layers;
  for (size_t l = 0; l < layers.size(); ++l)
    if (!layer_step_clear(p, layers[l], a, fa, sa.capsules[l], sa.sweeps[l], b, fb, sb.capsules[l],
                          sb.sweeps[l]))
      return false;
  return true;
}

void pair_clearances(const Problem& problem, const std::vector<JointPose>& poses,
                     std::vector<double>& clearance) {
  const Scene& s = *problem.scene;
  const size_t layers = s.model.layers.size();
  const long pairs = static_cast<long>(problem.pairs.size());
  std::vector<ArmFrame> frames;
  arm_frames(s.arms, poses, problem.params.threads, frames);
  clearance.resize(problem.pairs.size() * layers);
  parallel_for(problem.params.threads, pairs, 1024,
               [&](long k) { measure_pair(problem, frames, static_cast<size_t>(k), clearance); });
}

void update_clearances(const Problem& problem, const std::vector<JointPose>& from,
                       const std::vector<JointPose>& to, std::vector<double>& clearance,
                       std::vector<uint8_t>* far, std::vector<int>* updated) {
  const Scene& s = *problem.scene;
  const size_t n = from.size(), layers = s.model.layers.size();
  FIBERTWIN_DEMAND(to.size() == n && clearance.size() == problem.pairs.size() * layers,
                   "update_clearances: poses or clearances of another problem");
  // The same frames and the same capsule distance as pair_clearances, so the values are the ones
  // it would give; only the pairs with a member that moved are measured again.
  std::vector<uint8_t> moved(n, 0), framed(n, 0);
  bool any = false;
  for (size_t i = 0; i < n; ++i) any |= (moved[i] = !(from[i] == to[i])) != 0;
  if (updated) updated->clear();
  if (!any) return;
  std::vector<int> dirty;
  for (size_t k = 0; k < problem.pairs.size(); ++k) {
    const auto [i, j] = problem.pairs[k];
    if (!moved[i] && !moved[j]) continue;
    dirty.push_back(static_cast<int>(k));
    framed[i] = framed[j] = 1;
  }
  std::vector<ArmFrame> frames(n);
  parallel_for(problem.params.threads, static_cast<long>(n), 512, [&](long i) {
    if (framed[i]) frames[i] = arm_frame(s.arms[i], to[i]);
  });
  FIBERTWIN_DEMAND(!far || far->size() == clearance.size(),
                   "update_clearances: flags of another size");
  parallel_for(problem.params.threads, static_cast<long>(dirty.size()), 1024, [&](long d) {
    const size_t k = static_cast<size_t>(dirty[d]);
    if (far)
      bound_pair(problem, frames, k, clearance, *far);
    else
      measure_pair(problem, frames, k, clearance);
  });
  if (updated) *updated = std::move(dirty);
}

int guard_step(const Problem& problem, const std::vector<JointPose>& current,
               std::vector<JointPose>& next, std::vector<double>& clearance,
               std::vector<uint8_t>* far, std::vector<int>* updated) {
  const Scene& s = *problem.scene;
  const size_t n = current.size(), layers = s.model.layers.size();
  const double threshold = problem.params.guard_clearance_mm;

  // Move levels: 2 = the full proposed move, 1 = half of it, 0 = hold.
  std::vector<int8_t> level(n, 0), initial(n, 0);
  std::vector<JointPose> full = next, half(n);
  for (size_t i = 0; i < n; ++i) {
    if (next[i].alpha != current[i].alpha || next[i].beta != current[i].beta) level[i] = 2;
    half[i] = {quantize_angle(current[i].alpha + 0.5 * (full[i].alpha - current[i].alpha)),
               quantize_angle(current[i].beta + 0.5 * (full[i].beta - current[i].beta))};
  }
  initial = level;
  auto pose = [&](size_t i) -> const JointPose& {
    return level[i] == 2 ? full[i] : level[i] == 1 ? half[i] : current[i];
  };
  // A unit's keep-out (Arm::keep_out) cuts its own move as a pair would (and is counted as a
  // cut): holding is always allowed, since the pose it holds was accepted.
  for (size_t i = 0; i < n; ++i)
    while (level[i] > 0 && !keep_out_clear(s.arms[i], current[i], pose(i))) --level[i];

  std::vector<int> dirty;
  for (size_t k = 0; k < problem.pairs.size(); ++k)
    if (level[problem.pairs[k].first] || level[problem.pairs[k].second])
      dirty.push_back(static_cast<int>(k));

  std::vector<uint8_t> bad;
  std::vector<uint8_t> cut(n, 0);
  while (!dirty.empty()) {
    // Which pairs would violate the clearance with the current levels (pure, parallel).
    bad.assign(dirty.size(), 0);
    const long count = static_cast<long>(dirty.size());
    parallel_for(problem.params.threads, count, 256, [&](long d) {
      const int k = dirty[d];
      const auto [i, j] = problem.pairs[k];
      const Motion mi{&s.arms[i], current[i], pose(i)}, mj{&s.arms[j], current[j], pose(j)};
      for (size_t l = 0; l < layers; ++l) {
        const EnvelopeLayer& layer = s.model.layers[l];
        // Quick proof: the clearance now, less how far both capsules can move.
        const double reach = pair_sweep_bound(mi, mj, layer);
        const size_t x = k * layers + l;
        if (far && (*far)[x]) {
          // Kept as a bound: what it proves, it proves for the exact value too; else measure.
          if (kFarClearanceMm - reach >= threshold) continue;
          clearance[x] = exact_pair_clearance(problem, current, static_cast<size_t>(k), l);
          (*far)[x] = 0;
        }
        // A pair already closer than the guard clearance (a measured state in closed loop) may
        // lose at most 1 µm, and never half of what it has: it can move apart but never touch.
        const double now = clearance[x];
        const double limit = now >= threshold ? threshold
                             : now > 0        ? std::max(now - 1e-3, 0.5 * now)
                                              : now;
        // (The bound holds for any timing of the two moves, so it proves swept_apart as well.)
        if (now - reach >= limit) continue;
        const bool clear = problem.params.async_guard ? swept_apart(mi, mj, layer, limit)
                                                      : swept_clear(mi, mj, layer, limit);
        if (!clear) {
          bad[d] = 1;
          break;
        }
      }
    });
    // Cut the lower-priority mover of every violating pair by one level (in pair order).
    std::vector<int> reduced;
    for (size_t d = 0; d < dirty.size(); ++d) {
      if (!bad[d]) continue;
      const auto [i, j] = problem.pairs[dirty[d]];
      int loser;
      if (level[i] > 0 && level[j] > 0)
        loser = problem.rank[i] > problem.rank[j] ? i : j;
      else
        loser = level[i] > 0 ? i : j;
      FIBERTWIN_DEMAND(level[loser] > 0, "guard: a pair of held positioners is not clear");
      if (cut[loser] == 1) continue;
      cut[loser] = 1;
      reduced.push_back(loser);
    }
    for (int r : reduced) {
      --level[r];
      cut[r] = 0;
    }
    dirty.clear();
    for (int r : reduced)
      for (int k : problem.pairs_of[r]) dirty.push_back(k);
    std::sort(dirty.begin(), dirty.end());
    dirty.erase(std::unique(dirty.begin(), dirty.end()), dirty.end());
  }

  int cuts = 0;
  for (size_t i = 0; i < n; ++i) {
    next[i] = pose(i);
    if (level[i] < initial[i]) ++cuts;
  }
  update_clearances(problem, current, next, clearance, far, updated);
  return cuts;
}

}  // namespace fibertwin
