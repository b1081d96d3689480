#include <cstdio>

#include "models/error.h"
#include "tools/fibertwin/commands.h"

namespace fibertwin::cli {

int run_cli(int argc, const char* const* argv) {
  CLI::App app{"fibertwin: collision-free motion planning for fiber positioners"};
  app.require_subcommand(1);
  int exit_code = 0;
  add_plan_command(app, exit_code);
  add_check_command(app, exit_code);
  add_decollide_command(app, exit_code);
  add_export_command(app, exit_code);
  add_model_command(app, exit_code);
  add_scene_command(app, exit_code);
  add_bench_command(app, exit_code);
  add_render_command(app, exit_code);
  add_report_command(app, exit_code);
  add_validate_command(app, exit_code);
  add_twin_command(app, exit_code);
  add_regress_command(app, exit_code);
  add_campaign_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    exit_code = app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    exit_code = app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    exit_code = static_cast<int>(ExitCode::kUsage);
  }
  // The Python module runs this in a process that goes on: what was printed is out now.
  std::fflush(stdout);
  std::fflush(stderr);
  return exit_code;
}

}  // namespace fibertwin::cli
