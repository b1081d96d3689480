#include "twin/monte_carlo.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "models/error.h"
#include "planner/parallel.h"

namespace fibertwin {

MonteCarloResult run_trials(const Scene& scene, const Trajectory& tr, const TwinOptions& twin,
                            const Build& base, const BuildSpread& spread, const TrialOptions& o) {
  if (o.trials < 1 || o.trials > 100000)
    throw InputError("validate: --trials must lie in [1, 100000], got " + std::to_string(o.trials),
                     ExitCode::kUsage);
  const size_t count = static_cast<size_t>(o.trials);
  // Per trial only what the summary needs: a full field's margins are ten thousand pairs.
  struct Kept {
    TrialOutcome outcome;
    std::vector<PairMargin> margins;
    std::vector<std::pair<int, int>> touched;  // (id_a, id_b) of each contact episode
    std::vector<std::pair<int, int>> near;
    double planned_min_clearance_mm = 0;  // the same in every trial with neighbour pairs
  };
  std::vector<Kept> kept(count);
  TwinOptions quiet = twin;
  quiet.progress = nullptr;  // the trials' progress is counted here, not per replay
  auto run = [&](long t) {
    const Build build = sample_build(scene, base, spread, o.seed, t);
    const ReplayResult r = replay(scene, tr, quiet, build);
    Kept& k = kept[static_cast<size_t>(t)];
    TrialOutcome& out = k.outcome;
    out.trial = t;
    out.contacts = r.contacts.size();
    out.followed = r.followed();
    const BuildSummary b = summarise_build(r, scene.model.positioning_tolerance_mm);
    out.min_clearance_mm = b.min_clearance_mm;
    out.max_loss_mm = b.max_loss_mm;
    out.max_fiber_offset_mm = b.max_fiber_offset_mm;
    out.fibers_off = b.fibers_beyond_tolerance;
    k.planned_min_clearance_mm = b.planned_min_clearance_mm;
    k.margins = r.margins;
    for (const ContactEpisode& e : r.contacts) k.touched.emplace_back(e.id_a, e.id_b);
    for (const ContactEpisode& e : r.near_contacts) k.near.emplace_back(e.id_a, e.id_b);
  };
  // In batches, so that progress is told from this thread between them; two trials per thread
  // keep a slow trial from idling the others for long.
  const long batch = 2L * std::max(1, o.threads);
  for (long first = 0; first < o.trials; first += batch) {
    const long size = std::min(batch, o.trials - first);
    parallel_for(o.threads, size, 1, [&](long t) { run(first + t); });
    if (o.progress) o.progress(first + size);
  }

  MonteCarloResult result;
  result.planned_min_clearance_mm = std::numeric_limits<double>::infinity();
  // Pairs in id order, whatever thread ran which trial.
  std::map<std::pair<int, int>, PairRisk> pairs;
  auto risk = [&](const std::pair<int, int>& ab) -> PairRisk& {
    auto [it, fresh] = pairs.try_emplace(ab);
    if (fresh) {
      it->second.id_a = ab.first, it->second.id_b = ab.second;
      it->second.min_clearance_mm = std::numeric_limits<double>::infinity();
    }
    return it->second;
  };
  double worst_loss = 0;
  for (Kept& k : kept) {
    result.trials.push_back(k.outcome);
    result.trials_in_contact += k.outcome.contacts > 0;
    if (!k.margins.empty())
      result.planned_min_clearance_mm =
          std::min(result.planned_min_clearance_mm, k.planned_min_clearance_mm);
    worst_loss = std::max(worst_loss, k.outcome.max_loss_mm);
    std::sort(k.touched.begin(), k.touched.end());
    k.touched.erase(std::unique(k.touched.begin(), k.touched.end()), k.touched.end());
    for (const auto& ab : k.touched) ++risk(ab).trials_in_contact;
    for (const auto& ab : k.near) risk(ab);
  }
  // Every margin of a listed pair over all trials.
  for (const Kept& k : kept)
    for (const PairMargin& m : k.margins) {
      auto it = pairs.find({m.id_a, m.id_b});
      if (it == pairs.end()) continue;
      PairRisk& p = it->second;
      p.min_clearance_mm = std::min(p.min_clearance_mm, m.min_clearance_mm);
      p.planned_min_clearance_mm = m.planned_min_clearance_mm;  // the same in every trial
      p.max_loss_mm = std::max(p.max_loss_mm, m.max_loss_mm);
    }
  for (auto& [ab, p] : pairs) {
    p.contact_probability = static_cast<double>(p.trials_in_contact) / static_cast<double>(count);
    if (std::isinf(p.min_clearance_mm)) p.min_clearance_mm = 0;  // no margin: not a neighbour pair
    result.pairs.push_back(p);
  }
  std::stable_sort(result.pairs.begin(), result.pairs.end(),
                   [](const PairRisk& a, const PairRisk& b) {
                     return std::tie(b.trials_in_contact, a.min_clearance_mm) <
                            std::tie(a.trials_in_contact, b.min_clearance_mm);
                   });
  if (std::isinf(result.planned_min_clearance_mm)) result.planned_min_clearance_mm = 0;
  result.recommended_clearance_mm = std::ceil(worst_loss * 1000 - 1e-9) / 1000;
  return result;
}

}  // namespace fibertwin
