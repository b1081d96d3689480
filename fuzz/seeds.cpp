// fuzz_seeds SHARED_DATA OUT: writes the seed inputs that need converting (CSV layouts, targets
// and trajectories made from the real MOONS files) into OUT/<target>/; tools/fuzz copies the
// rest (PAF files, target lists, real CSV tables, the built-in models) as they are. Run at fuzz
// time into the build directory: nothing of shared/data is ever committed.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "fuzz/targets.h"
#include "models/error.h"
#include "planner/planner.h"
#include "scenes/generate.h"
#include "scenes/moons.h"
#include "scenes/trajectory.h"

int main(int argc, char** argv) {
  using namespace fibertwin;
  namespace fs = std::filesystem;
  if (argc != 3) {
    std::cerr << "usage: fuzz_seeds SHARED_DATA OUT\n";
    return 2;
  }
  const fs::path data = argv[1], out = argv[2];
  for (const char* t : {"layout", "targets", "trajectory"}) fs::create_directories(out / t);
  try {
    const Model moons = load_model("moons");
    // Real layouts and fields as CSV: the MOONS test cases and the 2016 focal plane.
    const fs::path root = data / "moons/from_Stefano";
    int k = 0;
    for (const char* cfg : {"20Pos/20Positioners.cfg", "60Pos/60Positioner.cfg",
                            "1006Pos/mpmcfgINSfps_2016_07_25.cfg"}) {
      if (!fs::exists(root / cfg)) continue;
      const Layout layout = read_moons_configuration((root / cfg).string(), moons);
      write_layout((out / "layout" / ("moons" + std::to_string(++k) + ".csv")).string(), layout);
    }
    // Targets and a planned trajectory for the 7-unit layout the fuzz targets check against.
    const Layout small = hex_layout(7, moons.pitch_mm);
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      FieldOptions field;
      field.seed = seed;
      const TargetSet targets = random_field(moons, small, field);
      write_targets((out / "targets" / ("hex7-" + std::to_string(seed) + ".csv")).string(),
                    targets);
      const Scene scene = make_scene(moons, small, targets);
      const PlanResult r = plan(make_problem(scene, PlannerParams{}));
      write_trajectory((out / "trajectory" / ("hex7-" + std::to_string(seed) + ".csv")).string(),
                       r.trajectory, small);
    }
    // Seeds made in code (a real checkpoint for the checkpoint target).
    for (const std::string& t : fuzz::target_names()) {
      int made = 0;
      for (const std::string& seed : fuzz::generated_seeds(t)) {
        fs::create_directories(out / t);
        std::ofstream(out / t / ("generated" + std::to_string(++made)), std::ios::binary) << seed;
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "fuzz_seeds: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
