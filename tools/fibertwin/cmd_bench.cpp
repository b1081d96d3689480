// `fibertwin bench`: the figures of docs/performance.md, on generated MOONS fields.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

#include "planner/planner.h"
#include "scenes/generate.h"
#include "tools/fibertwin/commands.h"
#include "tools/fibertwin/scene_options.h"

namespace fibertwin::cli {

namespace {
struct BenchOptions {
  std::string model = "moons";
  std::vector<int> sizes{1051, 5000, 20000};
  int seeds = 3;
  int threads = 1;
};

// The process's peak resident memory (VmHWM) in MB, or -1 where /proc does not give it.
double peak_resident_mb() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
  return -1;
}

// Starts the peak over from the memory resident now (Linux >= 4.0), so that each field's row
// gives its own peak; false where it cannot, and the peak is then the process's so far.
bool reset_peak_resident() {
  std::ofstream clear("/proc/self/clear_refs");
  clear << "5";
  clear.flush();
  return static_cast<bool>(clear);
}

int run_bench(const BenchOptions& o) {
  const Model model = load_model(o.model);
  std::printf("%-8s %-5s %-9s %-9s %-6s %-10s %-9s %-9s %-10s %-12s %-8s %-7s\n", "N", "seed",
              "targets", "converged", "steps", "makespan", "bound", "ratio", "plan_s",
              "us/step/pos", "peak_MB", "threads");
  bool per_field = true;
  for (int n : o.sizes)
    for (int seed = 1; seed <= o.seeds; ++seed) {
      Layout layout = hex_layout(n, model.pitch_mm);
      FieldOptions field;
      field.seed = static_cast<uint64_t>(seed);
      TargetSet targets = random_field(model, layout, field);
      const Scene scene = make_scene(model, layout, targets, "bench");
      PlannerParams params;
      params.threads = o.threads;
      per_field = reset_peak_resident() && per_field;
      const auto t0 = std::chrono::steady_clock::now();
      const Problem problem = make_problem(scene, params);
      const PlanResult r = plan(problem);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      int converged = 0;
      for (Outcome out : r.outcome) converged += out == Outcome::kConverged;
      std::printf("%-8d %-5d %-9zu %-9d %-6d %-10.2f %-9.2f %-9.3f %-10.3f %-12.3f %-8.1f %-7d\n",
                  n, seed, targets.targets.size(), converged, r.steps, r.makespan_s,
                  problem.lower_bound_s, r.makespan_s / problem.lower_bound_s, seconds,
                  1e6 * r.plan_seconds / (std::max(1, r.steps) * static_cast<double>(n)),
                  peak_resident_mb(), problem.params.threads);
      std::fflush(stdout);
    }
  if (!per_field)
    std::fprintf(stderr,
                 "bench: /proc/self/clear_refs is not writable: peak_MB is the process's peak so "
                 "far, not each field's\n");
  return 0;
}
}  // namespace

void add_bench_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* cmd = app.add_subcommand(
      "bench", "plan random fields of several sizes and print timings and quality");
  cmd->add_option("--model", o->model, "model")->capture_default_str();
  cmd->add_option("--sizes", o->sizes, "numbers of positioners")->capture_default_str();
  cmd->add_option("--seeds", o->seeds, "fields per size")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  add_threads_option(*cmd, o->threads, "threads");
  cmd->callback(guarded(exit_code, [o] { return run_bench(*o); }));
}

}  // namespace fibertwin::cli
