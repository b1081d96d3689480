// An independent re-verification of any trajectory against a scene: sweeps the linearly
// interpolated motion of every neighbour pair with the reference envelope, and checks
// convergence, speeds, joint ranges and the start pose (what `fibertwin check` prints).
#pragma once

#include <string>
#include <vector>

#include "scenes/trajectory.h"

namespace fibertwin {

struct CheckResult {
  struct Collision {
    int id_a = 0, id_b = 0;
    std::string layer;
    double t_s = 0;           ///< when the clearance is smallest
    double clearance_mm = 0;  ///< < 0: overlap depth
  };
  struct Violation {
    int id = 0;
    std::string what;  ///< "alpha speed", "beta range", "start pose", ...
    double t_s = 0;
    double value = 0, limit = 0;
  };
  std::vector<Collision> collisions;  ///< one per colliding pair and layer
  std::vector<Violation> violations;
  std::vector<std::string> layer_names;
  std::vector<double> min_clearance_mm;  ///< per layer, swept, to within 1e-4 mm
  int targets = 0, converged = 0;
  std::vector<int> unconverged_ids;
  double makespan_s = 0;

  bool ok() const { return collisions.empty() && violations.empty(); }
};

/// Verifies `trajectory` for `scene`. Deterministic for any `threads`.
CheckResult check_trajectory(const Scene& scene, const Trajectory& trajectory, int threads = 1);

}  // namespace fibertwin
