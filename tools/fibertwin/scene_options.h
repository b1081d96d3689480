// Command-line options shared by every subcommand that works on a scene.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "planner/params.h"
#include "scenes/scene.h"

namespace fibertwin::cli {

/// --guard-bodies, for every command that loads a model.
inline constexpr const char* kGuardBodiesHelp =
    "add a layer for each gap between the model's height bands that its 3-D bodies span "
    "(MOONS's curve between its layers), so the plan and check guard every body "
    "(fibertwin model --guard-bodies shows them)";

struct SceneOptions {
  std::string model = "moons";
  std::string layout;           ///< CSV or MOONS .cfg
  std::string targets;          ///< CSV or MOONS target list
  int hex = 0;                  ///< generate a hex layout of this many positioners
  int64_t random_targets = -1;  ///< generate a random field with this seed
  double fill = 1.0;
  bool open_parities = false;
  std::string black_dots;     ///< PFS: the cobras without a target park behind their dots
  bool skip_invalid = false;  ///< plan what can be planned, list the rest (plan only)
  bool guard_bodies = false;  ///< the model's layers and one per gap its bodies span
};

/// Adds --model, --guard-bodies, --layout, --targets, --hex, --random-targets, --fill,
/// --open-parities, --black-dots.
void add_scene_options(CLI::App& app, SceneOptions& options);

/// Builds the scene; with no layout and no --hex, the built-in default scene (the model's hex
/// focal plane of 1051 positioners with random targets, seed 1). Throws InputError.
Scene load_scene(const SceneOptions& options);

/// The flags of planner/param_table.h offered by `command` (kPlanFlag or kTwinFlag), bound to
/// `params`, with their help and ranges.
void add_planner_options(CLI::App& app, PlannerParams& params, unsigned command);

/// `--threads N` (1-256, or 0 for the cores that are free when the command starts), stored
/// resolved in `threads`.
CLI::Option* add_threads_option(CLI::App& app, int& threads, const std::string& help);

/// The model's drive dynamics when `wanted` (--dynamics), else none; a usage InputError naming
/// `command` when the model states none.
std::optional<DriveDynamics> drive_dynamics(const Model& model, bool wanted,
                                            const std::string& command);

/// Prints the error and returns its exit code.
int report_error(const std::exception& e);

/// A subcommand's CLI11 callback: runs `run` and stores its exit code, or the exit code of
/// the error it throws (printed by report_error).
template <typename Run>
std::function<void()> guarded(int& exit_code, Run run) {
  return [&exit_code, run] {
    try {
      exit_code = run();
    } catch (const std::exception& e) {
      exit_code = report_error(e);
    }
  };
}

}  // namespace fibertwin::cli
