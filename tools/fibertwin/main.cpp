// fibertwin: motion planner and digital twin for robotic fiber positioners.
#include <iostream>

#include "models/error.h"
#include "tools/fibertwin/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"fibertwin: collision-free motion planning for fiber positioners"};
  app.require_subcommand(1);
  int exit_code = 0;
  fibertwin::cli::add_plan_command(app, exit_code);
  fibertwin::cli::add_check_command(app, exit_code);
  fibertwin::cli::add_scene_command(app, exit_code);
  fibertwin::cli::add_bench_command(app, exit_code);
  fibertwin::cli::add_render_command(app, exit_code);
  fibertwin::cli::add_report_command(app, exit_code);
  fibertwin::cli::add_validate_command(app, exit_code);
  fibertwin::cli::add_twin_command(app, exit_code);
  fibertwin::cli::add_regress_command(app, exit_code);
  fibertwin::cli::add_campaign_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return static_cast<int>(fibertwin::ExitCode::kUsage);
  }
  return exit_code;
}
