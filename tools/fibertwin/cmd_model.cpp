// `fibertwin model`: a model's geometry, and whether its reference envelope contains its 3-D
// bodies (a plan `check` finds clear is then clear of them; what it does not contain only the
// twin's `validate --bodies` checks).
#include <algorithm>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "models/bodies.h"
#include "models/error.h"
#include "models/model.h"
#include "scenes/atomic_file.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {

struct ModelCommandOptions {
  std::string model = "moons";
  bool guard_bodies = false;
  std::string report;
  bool quiet = false;
};

int run_model(const ModelCommandOptions& o) {
  const Model m = o.guard_bodies ? with_body_layers(load_model(o.model)) : load_model(o.model);
  const std::vector<ShapeCover> cover = body_cover(m);
  size_t outside = 0;
  for (const ShapeCover& c : cover) outside += !c.contained();
  if (!o.report.empty()) {
    nlohmann::json j = {{"model", m.name},
                        {"alpha_length_mm", m.alpha_length_mm},
                        {"beta_length_mm", m.beta_length_mm},
                        {"pitch_mm", m.pitch_mm},
                        {"layers", nlohmann::json::array()},
                        {"bodies", nlohmann::json::array()},
                        {"contained", outside == 0}};
    for (const EnvelopeLayer& l : m.layers)
      j["layers"].push_back({{"layer", l.name},
                             {"s0_mm", l.s0_mm},
                             {"s1_mm", l.s1_mm},
                             {"radius_mm", l.radius_mm},
                             {"z_min_mm", l.z_min_mm},
                             {"z_max_mm", l.z_max_mm}});
    for (const ShapeCover& c : cover)
      j["bodies"].push_back({{"link", m.bodies[c.link].name},
                             {"frame", body_frame_name(m.bodies[c.link].frame)},
                             {"shape", c.shape},
                             {"zone", c.zone},
                             {"excess_mm", c.excess_mm},
                             {"contained", c.contained()}});
    write_file_atomically(o.report, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
  }
  if (!o.quiet) {
    std::printf("%s: alpha %.4g mm, beta %.4g mm, pitch %.4g mm\n", m.name.c_str(),
                m.alpha_length_mm, m.beta_length_mm, m.pitch_mm);
    int width = 8;
    for (const EnvelopeLayer& l : m.layers)
      width = std::max(width, static_cast<int>(l.name.size()));
    for (const EnvelopeLayer& l : m.layers)
      std::printf("  layer %-*s capsule s %.4g..%.4g mm, radius %.4g mm, z %.4g..%.4g mm\n", width,
                  l.name.c_str(), l.s0_mm, l.s1_mm, l.radius_mm, l.z_min_mm, l.z_max_mm);
    if (cover.empty())
      std::printf("no 3-D bodies: nothing to contain (validate --bodies needs them)\n");
    for (const ShapeCover& c : cover) {
      const BodyLink& link = m.bodies[c.link];
      if (c.contained())
        std::printf("  %-14s shape %zu: inside zone %s (%.4f mm to spare)\n", link.name.c_str(),
                    c.shape, c.zone.c_str(), -c.excess_mm);
      else if (c.zone.empty())
        std::printf("  %-14s shape %zu: in no zone (%.4f mm outside every height band)\n",
                    link.name.c_str(), c.shape, c.excess_mm);
      else
        std::printf("  %-14s shape %zu: %.4f mm outside zone %s\n", link.name.c_str(), c.shape,
                    c.excess_mm, c.zone.c_str());
    }
    if (!cover.empty())
      std::printf("%s\n", outside == 0     ? "contained: the envelope holds every body"
                          : o.guard_bodies ? "NOT CONTAINED: check cannot see every body; "
                                             "validate --bodies can"
                                           : "NOT CONTAINED: check cannot see every body; "
                                             "validate --bodies can, and plan and check "
                                             "--guard-bodies guard a part between the bands");
  }
  return outside == 0 ? 0 : static_cast<int>(ExitCode::kCollision);
}

}  // namespace

void add_model_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<ModelCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "model",
      "show a model's envelope and whether it contains the model's 3-D bodies (exit 1 if not)");
  cmd->add_option("--model", o->model,
                  "built-in model name (moons, desi, pfs, sdssv) or a model JSON file")
      ->capture_default_str();
  cmd->add_flag("--guard-bodies", o->guard_bodies, kGuardBodiesHelp);
  cmd->add_option("--report", o->report, "write the same as JSON");
  cmd->add_flag("--quiet", o->quiet, "print nothing; the exit code says it");
  cmd->callback(guarded(exit_code, [o] { return run_model(*o); }));
}

}  // namespace fibertwin::cli
