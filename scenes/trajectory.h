// The trajectory file (design.md §2): `id,t_s,alpha_deg,beta_deg`, sorted by id then t, every
// positioner of the layout sampled at the same times, linear interpolation between samples.
#pragma once

#include <string>
#include <vector>

#include "models/units.h"
#include "scenes/scene.h"

namespace fibertwin {

struct Trajectory {
  std::vector<double> times;  ///< shared sample times, s, starting at 0
  size_t positioners = 0;     ///< index-aligned with the layout
  std::vector<double> alpha;  ///< rad, [sample * positioners + index]
  std::vector<double> beta;

  size_t samples() const { return times.size(); }
  JointPose pose(size_t sample, size_t index) const {
    return {alpha[sample * positioners + index], beta[sample * positioners + index]};
  }
  /// Keeps the first `count` samples (no-op when there are fewer).
  void keep_samples(size_t count) {
    if (count >= samples()) return;
    times.resize(count);
    alpha.resize(count * positioners);
    beta.resize(count * positioners);
  }
};

/// Per positioner, the sample from which it starts to move (the last before its pose first
/// changes); LONG_MAX for one that never moves.
std::vector<long> move_starts(const Trajectory& trajectory);

/// Per positioner, the sample at which its last move ends; 0 for one that never moves.
std::vector<long> move_ends(const Trajectory& trajectory);

/// Drops the samples after the last move of any positioner ends (all but the first if none
/// moves): the move ends with its last motion.
void end_with_last_move(Trajectory& trajectory);

/// The same move played backwards: sample k is sample m - 1 - k, at time T - t[m - 1 - k] (T the
/// last time). The same poses pass by at the same speeds, so a move that is collision free and
/// within the speed limits stays so: what brings the positioners from the datum to their
/// targets brings them back (`plan --to-datum`).
Trajectory played_backwards(const Trajectory& trajectory);

/// Angles are written in degrees with 6 decimals, times with 6 decimals. Atomic.
void write_trajectory(const std::string& path, const Trajectory& trajectory, const Layout& layout);

/// Reads a trajectory for `layout`; throws InputError on unknown or missing ids, rows out of
/// order, differing sample times, or non-finite values.
Trajectory read_trajectory(const std::string& path, const Layout& layout);

}  // namespace fibertwin
