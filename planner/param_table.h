// Every planner parameter by its report name, in one table: the report's `parameters`, `regress
// --set`, `campaign --set` and the flags of `plan` and `twin` all come from it, so a new
// parameter is named, explained and bounded in one place.
#pragma once

#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "planner/params.h"

namespace fibertwin {

/// Which commands offer a parameter as a flag.
enum ParamCommands : unsigned {
  kNoFlag = 0,
  kPlanFlag = 1,
  kTwinFlag = 2,
  kBothFlags = 3,
  kDecollideFlag = 4,  ///< `fibertwin decollide` (the step and the clearance it keeps)
};

struct ParamEntry {
  const char* name;
  std::variant<double PlannerParams::*, int PlannerParams::*, bool PlannerParams::*> member;
  const char* flag = nullptr;  ///< "--dt"; a boolean's flag sets it, or clears it if "!--no-x"
  const char* help = nullptr;
  double min = 0, max = 0;  ///< the flag's range (numbers)
  unsigned commands = kNoFlag;
};

/// The parameters written in the report and settable by name (`threads` is not a parameter of
/// the plan: the plan is the same for any). `reverse` is the strategy (1 reverse, 0 forward),
/// set by `plan --strategy`.
const std::vector<ParamEntry>& planner_param_table();

/// Sets parameter `name` to `value` (an integer for int members, 0 or 1 for booleans and
/// `reverse`); the error, if any: an unknown name, a value of the wrong kind, not finite, or
/// outside the range of the parameter's flag.
std::optional<std::string> set_planner_param(PlannerParams& params, const std::string& name,
                                             double value);

/// The parameter's value as a number (booleans 0/1, `reverse` 1/0).
double planner_param_value(const PlannerParams& params, const ParamEntry& entry);

}  // namespace fibertwin
