// The planner's report (design.md §2, JSON) and the checker's.
#pragma once

#include <string>

#include "planner/check.h"
#include "planner/planner.h"

namespace fibertwin {

/// The report of a plan as pretty-printed JSON text: counts, ids by outcome, makespan against
/// the lower bound, minimum clearance per layer, the model and every parameter.
std::string plan_report_json(const Problem& problem, const PlanResult& result);

/// The result of `fibertwin check` as JSON text.
std::string check_report_json(const Scene& scene, const CheckResult& result);

}  // namespace fibertwin
