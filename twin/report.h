// The twin's JSON reports, as planner/report.h is the plan's: `fibertwin validate`'s for a
// replayed trajectory and `fibertwin twin`'s for a closed-loop run (docs/formats.md). Contact
// episodes are written alike in both; a fault's counters under the names its checkpoint uses.
#pragma once

#include <string>

#include "twin/closed_loop.h"
#include "twin/monte_carlo.h"
#include "twin/twin.h"

namespace fibertwin {

/// `fibertwin validate`'s report.
std::string replay_report_json(const Scene& scene, const ReplayResult& result,
                               const TwinOptions& options);

/// `fibertwin validate --trials`'s report: the spread and seed drawn from, one row per trial,
/// the pairs that touched or came near, the recommended guard clearance.
std::string monte_carlo_report_json(const Scene& scene, const MonteCarloResult& result,
                                    const TwinOptions& twin, const BuildSpread& spread,
                                    const TrialOptions& options);

/// `fibertwin twin`'s report.
std::string closed_loop_report_json(const Problem& problem, const ClosedLoopResult& result,
                                    const ClosedLoopOptions& options);

}  // namespace fibertwin
