#include "planner/param_table.h"

namespace fibertwin {

const std::vector<ParamEntry>& planner_param_table() {
  using P = PlannerParams;
  static const std::vector<ParamEntry> table = {
      {"dt_s", &P::dt_s},
      {"repulsion_gain", &P::repulsion_gain},
      {"zone_margin_mm", &P::zone_margin_mm},
      {"reach_margin_mm", &P::reach_margin_mm},
      {"avoid_min", &P::avoid_min},
      {"avoid_max", &P::avoid_max},
      {"guard_clearance_mm", &P::guard_clearance_mm},
      {"stall_time_s", &P::stall_time_s},
      {"max_time_s", &P::max_time_s},
      {"final_approach_s", &P::final_approach_s},
      {"escape_time_s", &P::escape_time_s},
      {"escape_to_goal_alpha", &P::escape_to_goal_alpha},
      {"max_escapes", &P::max_escapes},
      {"min_pace", &P::min_pace},
      {"patient", &P::patient},
      {"max_yields", &P::max_yields},
      {"joint_parities", &P::joint_parities},
      {"priorities", &P::priorities},
      {"async_guard", &P::async_guard},
      {"reverse", &P::reverse},
      {"reverse_rounds", &P::reverse_rounds},
      {"reverse_time_factor", &P::reverse_time_factor},
      {"reverse_yields", &P::reverse_yields},
      {"approach", &P::approach},
      {"promotions", &P::promotions},
      {"forward_fallback", &P::forward_fallback},
      {"parity_retry", &P::parity_retry},
      {"overlap_step_s", &P::overlap_step_s},
  };
  return table;
}

std::optional<std::string> set_planner_param(PlannerParams& params, const std::string& name,
                                             double value) {
  for (const ParamEntry& e : planner_param_table()) {
    if (name != e.name) continue;
    if (auto d = std::get_if<double PlannerParams::*>(&e.member)) {
      params.*(*d) = value;
    } else if (auto i = std::get_if<int PlannerParams::*>(&e.member)) {
      if (!(value >= -1e9 && value <= 1e9) || value != static_cast<double>(static_cast<int>(value)))
        return "parameter " + name + ": expected an integer";
      params.*(*i) = static_cast<int>(value);
    } else {
      if (value != 0 && value != 1) return "parameter " + name + ": expected 0 or 1";
      params.*std::get<bool PlannerParams::*>(e.member) = value == 1;
    }
    return std::nullopt;
  }
  return "unknown planner parameter '" + name + "' (see planner/params.h)";
}

double planner_param_value(const PlannerParams& params, const ParamEntry& entry) {
  if (auto d = std::get_if<double PlannerParams::*>(&entry.member)) return params.*(*d);
  if (auto i = std::get_if<int PlannerParams::*>(&entry.member)) return params.*(*i);
  return params.*std::get<bool PlannerParams::*>(entry.member) ? 1.0 : 0.0;
}

}  // namespace fibertwin
