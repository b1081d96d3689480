#include "tools/fibertwin/regress_runner.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>

#include "models/error.h"
#include "planner/check.h"
#include "planner/param_table.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "scenes/pfs.h"
#include "scenes/scene.h"
#include "twin/twin.h"

namespace fibertwin::cli {

void set_planner_param(PlannerParams& p, const std::string& name, double v,
                       const std::string& origin) {
  if (const auto error = fibertwin::set_planner_param(p, name, v))
    throw InputError(origin, 0, *error);
}

std::map<std::string, double> parse_set_options(const std::vector<std::string>& set) {
  std::map<std::string, double> out;
  for (const std::string& s : set) {
    const size_t eq = s.find('=');
    const std::string text = eq == std::string::npos ? "" : s.substr(eq + 1);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !std::isfinite(v))
      throw InputError("--set " + s + ": expected NAME=NUMBER, e.g. repulsion_gain=0.3",
                       ExitCode::kUsage);
    PlannerParams probe;
    set_planner_param(probe, s.substr(0, eq), v, "--set");
    out[s.substr(0, eq)] = v;
  }
  return out;
}

Scene load_recorded_scene(const RecordedField& f, const std::string& shared_data) {
  Model model = load_model(f.model);
  Layout layout;
  if (f.hex > 0) {
    layout = hex_layout(f.hex, model.pitch_mm);
  } else {
    std::string path = resolve_field_path(f, f.layout, shared_data);
    // The calibration may name several files, joined by '+' (PFS: fiducials and interference).
    if (!f.calibration.empty())
      for (const std::string& one : split_joined_paths(f.calibration))
        path.append(1, '+').append(resolve_field_path(f, one, shared_data));
    layout = read_any_layout(path, model);
  }
  const std::vector<BlackDot> dots =
      f.black_dots.empty() ? std::vector<BlackDot>{}
                           : read_black_dots(resolve_field_path(f, f.black_dots, shared_data));
  TargetSet targets;
  if (f.random_seed) {
    FieldOptions options;
    for (const BlackDot& d : dots) options.parking.emplace_back(d.id, d.center);
    options.seed = *f.random_seed;
    options.fill_fraction = f.fill;
    options.open_parities = f.open_parities;
    targets = random_field(model, layout, options);
    // The generator draws in the model's patrol annulus; keep what each unit's own arms reach
    // (the DESI calibration gives every unit its lengths).
    std::map<int, const LayoutEntry*> by_id;
    for (const LayoutEntry& e : layout.positioners) by_id[e.id] = &e;
    std::erase_if(targets.targets, [&](const Target& t) {
      const LayoutEntry& e = *by_id.at(t.id);
      Arm arm = make_arm(model, e.base, e.orient);
      arm.l1 = e.arm.alpha_length.value_or(arm.l1);
      arm.l2 = e.arm.beta_length.value_or(arm.l2);
      return !reachable(arm, t.position);
    });
  } else {
    targets = read_any_targets(resolve_field_path(f, f.targets, shared_data), layout, &model);
  }
  if (!f.black_dots.empty()) targets = park_behind_dots(dots, model, layout, std::move(targets));
  return make_scene(std::move(model), std::move(layout), std::move(targets), f.name);
}

RecordedOutcome replay_recorded_field(const RecordedField& f, const ReplayOptions& o,
                                      double* seconds) {
  const auto t0 = std::chrono::steady_clock::now();
  const Scene scene = load_recorded_scene(f, o.shared_data);
  PlannerParams params;
  for (const auto& [name, value] : f.params) set_planner_param(params, name, value, f.path);
  for (const auto& [name, value] : o.set) set_planner_param(params, name, value, "--set");
  params.threads = o.threads;
  const Problem problem = make_problem(scene, params);
  const PlanResult result = plan(problem);

  RecordedOutcome out;
  out.positioners = static_cast<int>(scene.arms.size());
  for (size_t i = 0; i < scene.arms.size(); ++i) {
    if (scene.target_of[i] < 0) continue;
    ++out.targets;
    if (result.outcome[i] == Outcome::kConverged)
      ++out.converged;
    else
      out.unconverged_ids.push_back(scene.layout.positioners[i].id);
  }
  out.makespan_s = result.makespan_s;
  for (size_t l = 0; l < scene.model.layers.size(); ++l)
    out.min_clearance_mm[scene.model.layers[l].name] = result.min_clearance_mm[l];
  out.steps = result.steps;
  out.digest = digest_hex(trajectory_digest(result.trajectory, scene.layout));

  // The swept checker, independent of the planner's own guard.
  const CheckResult check = check_trajectory(scene, result.trajectory, o.threads);
  out.check = check.ok() ? "ok"
                         : std::to_string(check.collisions.size()) + " collisions, " +
                               std::to_string(check.violations.size()) + " violations";
  // The twin, where the manifest asks for it (it costs ~2 s per simulated second at 1000 units).
  if (f.twin && o.twin) {
    const ReplayResult r = replay(scene, result.trajectory, TwinOptions());
    out.twin = r.clean()             ? "clean"
               : !r.contacts.empty() ? std::to_string(r.contacts.size()) + " contacts"
                                     : std::to_string(r.follow_faults.size()) + " not followed";
  } else {
    out.twin = "not run";
  }
  if (seconds)
    *seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace fibertwin::cli
