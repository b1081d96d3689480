// The `fibertwin` command line, and its subcommands: each registers itself on the app and stores
// its exit code.
#pragma once

#include <CLI/CLI.hpp>

namespace fibertwin::cli {

/// The whole command line: parses `argv` (argv[0] names the program in the help), runs the
/// subcommand and returns its exit code (README: exit codes). `python -m fibertwin` calls it too.
int run_cli(int argc, const char* const* argv);

void add_plan_command(CLI::App& app, int& exit_code);
void add_check_command(CLI::App& app, int& exit_code);
void add_scene_command(CLI::App& app, int& exit_code);
void add_bench_command(CLI::App& app, int& exit_code);
void add_render_command(CLI::App& app, int& exit_code);
void add_report_command(CLI::App& app, int& exit_code);
void add_validate_command(CLI::App& app, int& exit_code);
void add_twin_command(CLI::App& app, int& exit_code);
void add_regress_command(CLI::App& app, int& exit_code);
void add_campaign_command(CLI::App& app, int& exit_code);
void add_decollide_command(CLI::App& app, int& exit_code);
void add_export_command(CLI::App& app, int& exit_code);
void add_model_command(CLI::App& app, int& exit_code);

}  // namespace fibertwin::cli
