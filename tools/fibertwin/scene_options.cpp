#include "tools/fibertwin/scene_options.h"

#include <iostream>

#include "models/bodies.h"
#include "models/error.h"
#include "planner/parallel.h"
#include "planner/param_table.h"
#include "scenes/generate.h"
#include "scenes/pfs.h"

namespace fibertwin::cli {

void add_planner_options(CLI::App& app, PlannerParams& params, unsigned command) {
  for (const ParamEntry& e : planner_param_table()) {
    if (!(e.commands & command)) continue;
    if (auto d = std::get_if<double PlannerParams::*>(&e.member))
      app.add_option(e.flag, params.*(*d), e.help)
          ->check(CLI::Range(e.min, e.max))
          ->capture_default_str();
    else if (auto i = std::get_if<int PlannerParams::*>(&e.member))
      app.add_option(e.flag, params.*(*i), e.help)
          ->check(CLI::Range(static_cast<int>(e.min), static_cast<int>(e.max)))
          ->capture_default_str();
    else
      app.add_flag(e.flag, params.*std::get<bool PlannerParams::*>(e.member), e.help);
  }
}

CLI::Option* add_threads_option(CLI::App& app, int& threads, const std::string& help) {
  // One validator that checks, then resolves 0 (CLI11 runs a transform before any check).
  return app.add_option("--threads", threads, help + " (0 = the cores free now)")
      ->transform(CLI::Validator(
          [](std::string& value) {
            int n = -1;
            size_t used = 0;
            try {
              n = std::stoi(value, &used);
            } catch (const std::exception&) {
            }
            if (used != value.size() || n < 0 || n > 256)
              return "a thread count from 0 to 256, not '" + value + "'";
            value = std::to_string(resolve_threads(n));
            return std::string();
          },
          "0-256", "threads"))
      ->capture_default_str();
}

void add_scene_options(CLI::App& app, SceneOptions& o) {
  app.add_option("--model", o.model,
                 "built-in model name (moons, desi, pfs, sdssv) or a model JSON file")
      ->capture_default_str();
  app.add_flag("--guard-bodies", o.guard_bodies, kGuardBodiesHelp);
  app.add_option("--layout", o.layout,
                 "layout: CSV (id,x_mm,y_mm,...) or a MOONS PAF configuration (.cfg)");
  app.add_option("--targets", o.targets, "targets: CSV (id,x_mm,y_mm,...) or a MOONS target list");
  app.add_option("--hex", o.hex, "generate a hex layout of N positioners at the model's pitch")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--random-targets", o.random_targets,
                 "generate a random target field with this seed")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--fill", o.fill, "share of positioners given a random target")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_flag("--open-parities", o.open_parities,
               "leave the random field's parities to the planner");
  app.add_option("--black-dots", o.black_dots,
                 "PFS black dots (black_dots_mm-*.csv): every cobra without a target parks its "
                 "fiber behind its dot");
}

Scene load_scene(const SceneOptions& o) {
  Model model = o.guard_bodies ? with_body_layers(load_model(o.model)) : load_model(o.model);
  if (!o.layout.empty() && o.hex > 0)
    throw InputError("--layout and --hex are exclusive: give one", ExitCode::kUsage);
  if (!o.targets.empty() && o.random_targets >= 0)
    throw InputError("--targets and --random-targets are exclusive: give one", ExitCode::kUsage);
  const bool default_scene = o.layout.empty() && o.hex == 0;
  Layout layout = !o.layout.empty() ? read_any_layout(o.layout, model)
                                    : hex_layout(default_scene ? 1051 : o.hex, model.pitch_mm);
  std::string name =
      !o.layout.empty() ? o.layout : "hex " + std::to_string(layout.positioners.size());
  std::vector<Skipped> unparked;
  const std::vector<BlackDot> dots =
      o.black_dots.empty() ? std::vector<BlackDot>{} : read_black_dots(o.black_dots);
  TargetSet targets;
  if (!o.targets.empty()) {
    targets = read_any_targets(o.targets, layout, &model);
    name += " / " + o.targets;
  } else if (o.random_targets >= 0 || default_scene) {
    FieldOptions field;
    field.seed = o.random_targets >= 0 ? static_cast<uint64_t>(o.random_targets) : 1;
    field.fill_fraction = o.fill;
    field.open_parities = o.open_parities;
    for (const BlackDot& d : dots) field.parking.emplace_back(d.id, d.center);
    targets = random_field(model, layout, field);
    name += " / random seed " + std::to_string(field.seed);
  } else {
    throw InputError("no targets: give --targets FILE or --random-targets SEED", ExitCode::kUsage);
  }
  if (!o.black_dots.empty()) {
    targets = park_behind_dots(dots, model, layout, std::move(targets), &unparked);
    name += " + black dots";
  }
  if (default_scene) name = model.name + " default (" + name + ")";
  Scene scene =
      make_scene(std::move(model), std::move(layout), std::move(targets), name, o.skip_invalid);
  for (Skipped& u : unparked) {
    u.where = o.black_dots;
    scene.skipped.push_back(std::move(u));
  }
  return scene;
}

int report_error(const std::exception& e) {
  std::cerr << "fibertwin: " << e.what() << "\n";
  if (const auto* input = dynamic_cast<const InputError*>(&e))
    return static_cast<int>(input->code());
  if (dynamic_cast<const InternalError*>(&e)) return static_cast<int>(ExitCode::kInternal);
  return static_cast<int>(ExitCode::kInternal);
}

std::optional<DriveDynamics> drive_dynamics(const Model& model, bool wanted,
                                            const std::string& command) {
  if (!wanted) return std::nullopt;
  if (!model.dynamics)
    throw InputError(command + " --dynamics: the model '" + model.name +
                         "' states no drive dynamics (a \"dynamics\" section, docs/formats.md)",
                     ExitCode::kUsage);
  return model.dynamics;
}

}  // namespace fibertwin::cli
