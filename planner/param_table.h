// Every planner parameter by its report name, in one table: the report's `parameters`, `regress
// --set` and `campaign --set` all go through it, so a new parameter is named in one place.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "planner/params.h"

namespace fibertwin {

struct ParamEntry {
  const char* name;
  std::variant<double PlannerParams::*, int PlannerParams::*, bool PlannerParams::*> member;
};

/// The parameters written in the report and settable by name (`threads` is not a parameter of
/// the plan: the plan is the same for any). `reverse` is the strategy (1 reverse, 0 forward).
const std::vector<ParamEntry>& planner_param_table();

/// Sets parameter `name` to `value` (an integer for int members, 0 or 1 for booleans and
/// `reverse`); the error, if any: an unknown name or a value of the wrong kind.
std::optional<std::string> set_planner_param(PlannerParams& params, const std::string& name,
                                             double value);

/// The parameter's value as a number (booleans 0/1, `reverse` 1/0).
double planner_param_value(const PlannerParams& params, const ParamEntry& entry);

}  // namespace fibertwin
