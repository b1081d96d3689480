// The planner's report (design.md §2, JSON) and the checker's.
#pragma once

#include <string>

#include "planner/check.h"
#include "planner/decollide.h"
#include "planner/planner.h"

namespace fibertwin {

/// The report of a plan as pretty-printed JSON text: counts, ids by outcome, makespan against
/// the lower bound, minimum clearance per layer, the model and every parameter.
std::string plan_report_json(const Problem& problem, const PlanResult& result);

/// The result of `fibertwin check` as JSON text.
std::string check_report_json(const Scene& scene, const CheckResult& result);

/// The result of `fibertwin decollide` as JSON text: the pairs touching at the start and at the
/// end (ids, clearance before and after, mm), and each joint's motion of every unit moved (deg).
std::string decollide_report_json(const Scene& scene, const DecollideResult& result);

}  // namespace fibertwin
