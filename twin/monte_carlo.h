// A Monte Carlo over as-built units (issue 13, item 3): the nominal plan replayed in the twin on
// many builds drawn from the instrument's spread, to learn how likely each pair is to touch and
// what guard clearance would have kept every build apart.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "twin/twin.h"

namespace fibertwin {

struct TrialOptions {
  long trials = 100;
  uint64_t seed = 1;
  int threads = 1;  ///< trials run side by side, one twin each; the result is the same for any
  /// Called with the trials finished so far, from the calling thread; for display.
  std::function<void(long)> progress;
};

/// One build's replay, summarised.
struct TrialOutcome {
  long trial = 0;
  size_t contacts = 0;             ///< contact episodes (pair and layer)
  double min_clearance_mm = 0;     ///< the least of any pair as built
  double max_loss_mm = 0;          ///< the most clearance any pair lost where it was tight
  double max_fiber_offset_mm = 0;  ///< the fiber furthest from where the plan puts it
  size_t fibers_off = 0;           ///< fibers further than the positioning tolerance
  bool followed = true;
};

/// A pair over all trials; listed when it touched or came within the near margin in any.
struct PairRisk {
  int id_a = 0, id_b = 0;
  long trials_in_contact = 0;
  double contact_probability = 0;  ///< trials_in_contact / trials
  double min_clearance_mm = 0;     ///< the least over the trials
  double planned_min_clearance_mm = 0;
  double max_loss_mm = 0;
};

struct MonteCarloResult {
  std::vector<TrialOutcome> trials;  ///< in trial order
  std::vector<PairRisk> pairs;       ///< the most likely to touch first, then the closest
  long trials_in_contact = 0;
  double planned_min_clearance_mm = 0;  ///< over every pair, as planned
  /// The largest loss of clearance over every trial and pair where the plan had it tight
  /// (PairMargin::max_loss_mm), rounded up to the micrometre: a plan whose guard keeps at least
  /// this clearance (plan --guard-clearance) keeps every sampled build apart, as far as a build
  /// costs another plan what it cost this one.
  double recommended_clearance_mm = 0;
};

/// Replays `trajectory` on `options.trials` builds, trial t being
/// sample_build(scene, base, spread, options.seed, t).
MonteCarloResult run_trials(const Scene& scene, const Trajectory& trajectory,
                            const TwinOptions& twin, const Build& base, const BuildSpread& spread,
                            const TrialOptions& options);

}  // namespace fibertwin
