#include "planner/param_table.h"

#include <cmath>
#include <string>

namespace fibertwin {

const std::vector<ParamEntry>& planner_param_table() {
  using P = PlannerParams;
  static const std::vector<ParamEntry> table = {
      {"dt_s", &P::dt_s, "--dt", "planner step and sample interval (s)", 1e-4, 10.0,
       kBothFlags | kDecollideFlag},
      {"repulsion_gain", &P::repulsion_gain, "--repulsion-gain", "lambda2/lambda1 of eq. (7)", 0,
       1e6, kBothFlags},
      {"zone_margin_mm", &P::zone_margin_mm, "--zone-margin",
       "zone ellipses contain the envelope grown by this (mm)", 0, 10, kBothFlags},
      {"reach_margin_mm", &P::reach_margin_mm},
      {"avoid_min", &P::avoid_min, "--avoid-min", "smallest avoidance zone (weighted distance)", 0,
       100, kBothFlags},
      {"avoid_max", &P::avoid_max, "--avoid-max", "largest avoidance zone (weighted distance)", 0,
       100, kBothFlags},
      {"guard_clearance_mm", &P::guard_clearance_mm, "--guard-clearance",
       "hard clearance the guard keeps (mm)", 0, 10, kBothFlags | kDecollideFlag},
      {"stall_time_s", &P::stall_time_s, "--stall-time",
       "stop after this long without progress (s)", 0.01, 1000, kBothFlags},
      {"max_time_s", &P::max_time_s, "--max-time",
       "cap on the move (s); 0 = max(2 x lower bound, lower bound + 10 s)", 0, 1e5, kBothFlags},
      {"final_approach_s", &P::final_approach_s, "--final-approach",
       "the repulsion fades out over this last part of a move (s)", 0, 100, kBothFlags},
      {"escape_time_s", &P::escape_time_s, "--escape-time",
       "no progress for this long: retract and go round (s)", 0.01, 1000, kBothFlags},
      {"escape_to_goal_alpha", &P::escape_to_goal_alpha, "!--escape-in-place",
       "retract without turning to the goal's alpha", 0, 0, kBothFlags},
      {"max_escapes", &P::max_escapes, "--max-escapes", "retractions per positioner (0 = none)", 0,
       100, kBothFlags},
      {"min_pace", &P::min_pace},
      {"patient", &P::patient},
      {"max_yields", &P::max_yields, "--max-yields",
       "times a positioner steps aside for a stuck neighbour (0 = never)", 0, 100, kBothFlags},
      {"joint_parities", &P::joint_parities, "!--no-joint-parities",
       "keep the faster parity of each target", 0, 0, kBothFlags},
      {"priorities", &P::priorities, "!--no-priorities", "give every positioner the same zone size",
       0, 0, kBothFlags},
      // The twin's closed loop guards for any timing unless `twin --sync-guard`.
      {"async_guard", &P::async_guard, "--async-guard",
       "keep every step safe for any timing of a pair's two moves (electronics that may start, "
       "stop or lose a step's command per positioner)",
       0, 0, kPlanFlag},
      {"reverse", &P::reverse},  // `plan --strategy`
      {"reverse_rounds", &P::reverse_rounds, "--reverse-rounds",
       "descents back, each leaving out what the last could not bring home", 1, 100, kPlanFlag},
      {"reverse_time_factor", &P::reverse_time_factor, "--reverse-time-factor",
       "a descent back ends at this many lower bounds", 1, 100, kPlanFlag},
      {"reverse_yields", &P::reverse_yields},
      {"reverse_greedy", &P::reverse_greedy, "!--no-greedy-way-back",
       "the DNF's way back only: not also stepped as SDSS-V's planner steps it", 0, 0, kPlanFlag},
      {"arrival_stall_s", &P::arrival_stall_s},
      {"reverse_arrival_stall_s", &P::reverse_arrival_stall_s},
      {"approach", &P::approach},
      {"promotions", &P::promotions},
      {"forward_fallback", &P::forward_fallback},
      {"parity_retry", &P::parity_retry},
      {"overlap_step_s", &P::overlap_step_s},
      {"finish", &P::finish, "!--no-finish",
       "leave those the descents leave short where they are (no finishing searches)", 0, 0,
       kPlanFlag},
      {"finish_time_factor", &P::finish_time_factor, "--finish-time-factor",
       "the finishing searches may extend a move to this many lower bounds (--max-time, where "
       "given, caps the whole move)",
       1, 100, kPlanFlag},
      {"compact", &P::compact, "!--no-compact",
       "keep the move as planned: no earlier start for those that start late", 0, 0, kPlanFlag},
      {"compact_passes", &P::compact_passes, "--compact-passes",
       "climbs of the compaction ladder, each on the move the last shortened (1 = the quickest "
       "plan, a longer move)",
       1, 100, kPlanFlag},
  };
  return table;
}

std::optional<std::string> set_planner_param(PlannerParams& params, const std::string& name,
                                             double value) {
  for (const ParamEntry& e : planner_param_table()) {
    if (name != e.name) continue;
    if (!std::isfinite(value)) return "parameter " + name + ": expected a finite number";
    // The flag's range holds however the parameter is set (--set, Python, a manifest).
    if (e.min < e.max && !(value >= e.min && value <= e.max))
      return "parameter " + name + ": " + std::to_string(value) + " is outside [" +
             std::to_string(e.min) + ", " + std::to_string(e.max) + "]" +
             (e.flag ? std::string(" (") + e.flag + ")" : std::string());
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
