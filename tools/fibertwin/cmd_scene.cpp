#include <cstdio>

#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {
struct SceneCommandOptions {
  SceneOptions scene;
  std::string layout_out, targets_out;
};
}  // namespace

void add_scene_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<SceneCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "scene",
      "write a scene (generated, or read from MOONS files) as fibertwin CSV layout and targets");
  add_scene_options(*cmd, o->scene);
  cmd->add_option("--layout-out", o->layout_out, "layout CSV to write")->required();
  cmd->add_option("--targets-out", o->targets_out, "targets CSV to write")->required();
  cmd->callback(guarded(exit_code, [o] {
    const Scene scene = load_scene(o->scene);
    write_layout(o->layout_out, scene.layout);
    write_targets(o->targets_out, scene.targets);
    std::printf("%s: %zu positioners, %zu targets\nlayout: %s\ntargets: %s\n", scene.name.c_str(),
                scene.arms.size(), scene.targets.targets.size(), o->layout_out.c_str(),
                o->targets_out.c_str());
    return 0;
  }));
}

}  // namespace fibertwin::cli
