// The planner's report (design.md §2, JSON) and the checker's.
#pragma once

#include <string>

#include "planner/check.h"
#include "planner/decollide.h"
#include "planner/drive.h"
#include "planner/planner.h"
#include "scenes/waveform.h"

namespace fibertwin {

/// The report of a plan as pretty-printed JSON text: counts, ids by outcome, makespan against
/// the lower bound, minimum clearance per layer, the model and every parameter; with `drive`
/// (plan --drive, whose move `result` then holds) how the driver's move follows the plan.
std::string plan_report_json(const Problem& problem, const PlanResult& result,
                             const DriveResult* drive = nullptr);

/// The result of `fibertwin check` as JSON text; with `motor` (check --motor) its violations of
/// the model's drive rules.
std::string check_report_json(const Scene& scene, const CheckResult& result,
                              const std::vector<WaveformViolation>* motor = nullptr);

/// The result of `fibertwin decollide` as JSON text: the pairs touching at the start and at the
/// end (ids, clearance before and after, mm), and each joint's motion of every unit moved (deg).
std::string decollide_report_json(const Scene& scene, const DecollideResult& result);

}  // namespace fibertwin
