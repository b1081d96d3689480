// The twin's replay speed (issue 3: validating the move of a 1051-positioner MOONS field faster
// than real time on one core). The counter `cpu_per_sim_s` is CPU seconds per simulated second:
// below 1 is faster than real time. Fields are generated and planned once per size, outside the
// timed loop, by the same code as the tests and the CLI (scenes/generate.h, plan()).
//
//   build-twin/bin/bench_twin --benchmark_filter=Replay
#include <map>
#include <memory>

#include <benchmark/benchmark.h>

#include "planner/planner.h"
#include "scenes/generate.h"
#include "twin/twin.h"

namespace fibertwin {
namespace {

struct PlannedField {
  Scene scene;
  PlanResult plan;
};

// A hex MOONS field of n positioners with random targets (seed 1, as `fibertwin plan --hex N
// --random-targets 1`), planned by the DNF planner.
const PlannedField& planned_field(int n) {
  static std::map<int, std::unique_ptr<PlannedField>> cache;
  auto& slot = cache[n];
  if (!slot) {
    slot = std::make_unique<PlannedField>();
    const Model model = load_model("moons");
    const Layout layout = hex_layout(n, model.pitch_mm);
    slot->scene = make_scene(model, layout, random_field(model, layout, FieldOptions{}), "bench");
    slot->plan = plan(make_problem(slot->scene, PlannerParams{}));
  }
  return *slot;
}

// Arguments: positioners, substep in milliseconds.
void BM_Replay(benchmark::State& state) {
  const PlannedField& f = planned_field(static_cast<int>(state.range(0)));
  TwinOptions options;
  options.substep_s = static_cast<double>(state.range(1)) * 1e-3;
  double simulated = 0;
  size_t contacts = 0;
  for (auto _ : state) {
    const ReplayResult r = replay(f.scene, f.plan.trajectory, options);
    simulated += r.simulated_s;
    contacts = r.contacts.size();
    benchmark::DoNotOptimize(r.max_tracking_error_rad);
  }
  state.counters["simulated_s"] = simulated / static_cast<double>(state.iterations());
  state.counters["contacts"] = static_cast<double>(contacts);
  // CPU seconds per simulated second: with UseRealTime off, the timer is process CPU time.
  state.counters["cpu_per_sim_s"] =
      benchmark::Counter(simulated, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_Replay)
    ->ArgNames({"n", "substep_ms"})
    ->Args({91, 10})
    ->Args({1051, 10})
    ->Args({1051, 25})
    ->Args({1051, 50})
    ->Unit(benchmark::kSecond)
    ->MeasureProcessCPUTime()
    ->Iterations(1);

}  // namespace
}  // namespace fibertwin

BENCHMARK_MAIN();
