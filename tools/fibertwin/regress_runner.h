// Replays a recorded field (scenes/recorded.h): builds its scene, plans it, checks the
// trajectory with the swept checker and, for small fields, replays it in the twin. Lives in
// tools/ because it ties the planner and the twin together.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "planner/params.h"
#include "scenes/recorded.h"

namespace fibertwin::cli {

struct ReplayOptions {
  std::string shared_data;  ///< the folder that "shared:" paths are under
  int threads = 1;
  std::map<std::string, double> set;  ///< parameter overrides on top of the manifest's
  bool twin = true;                   ///< run the twin where the manifest asks for it
};

/// Sets the PlannerParams member called `name` (as in the report: repulsion_gain, dt_s, ...);
/// booleans take 0 or 1. Throws InputError naming `origin` for an unknown name or bad value.
void set_planner_param(PlannerParams& params, const std::string& name, double value,
                       const std::string& origin);

/// Parses `--set NAME=NUMBER` options (regress, campaign), each checked against PlannerParams.
/// Throws InputError (exit 2) for a malformed one or an unknown name.
std::map<std::string, double> parse_set_options(const std::vector<std::string>& set);

/// The scene of a recorded field. Throws InputError for unreadable inputs.
Scene load_recorded_scene(const RecordedField& field, const std::string& shared_data);

/// Plans, checks and (optionally) twins the field; the outcome to compare with the stored one.
/// `seconds` gets the wall time of the whole replay.
RecordedOutcome replay_recorded_field(const RecordedField& field, const ReplayOptions& options,
                                      double* seconds = nullptr);

}  // namespace fibertwin::cli
