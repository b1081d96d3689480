// `fibertwin bench`: the figures of docs/performance.md, on generated MOONS fields.
#include <chrono>
#include <cstdio>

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

int run_bench(const BenchOptions& o) {
  const Model model = load_model(o.model);
  std::printf("%-8s %-5s %-9s %-9s %-10s %-9s %-9s %-10s %-12s\n", "N", "seed", "targets",
              "converged", "makespan", "bound", "ratio", "plan_s", "us/step/pos");
  for (int n : o.sizes)
    for (int seed = 1; seed <= o.seeds; ++seed) {
      Layout layout = hex_layout(n, model.pitch_mm);
      FieldOptions field;
      field.seed = static_cast<uint64_t>(seed);
      TargetSet targets = random_field(model, layout, field);
      const Scene scene = make_scene(model, layout, targets, "bench");
      PlannerParams params;
      params.threads = o.threads;
      const auto t0 = std::chrono::steady_clock::now();
      const Problem problem = make_problem(scene, params);
      const PlanResult r = plan(problem);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      int converged = 0;
      for (Outcome out : r.outcome) converged += out == Outcome::kConverged;
      std::printf("%-8d %-5d %-9zu %-9d %-10.2f %-9.2f %-9.3f %-10.3f %-12.3f\n", n, seed,
                  targets.targets.size(), converged, r.makespan_s, problem.lower_bound_s,
                  r.makespan_s / problem.lower_bound_s, seconds,
                  1e6 * r.plan_seconds / (std::max(1, r.steps) * static_cast<double>(n)));
      std::fflush(stdout);
    }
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
