// The fuzz targets as plain functions, shared by the libFuzzer executables (fuzz_*.cpp) and the
// ctest replay of tests/fuzz_regressions/, so a crash found once stays a regression test.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace fibertwin::fuzz {

/// The targets: "layout", "targets", "trajectory", "model", "moons_paf", "moons_targets",
/// "planner", "yanny" (SDSS-V fields), "recorded" (manifests), "faults" (twin fault files),
/// "desi" (fp-metrology), "checkpoint" (a closed-loop checkpoint, resumed for one step),
/// "sdssv_layout" (positionerTable, wokCoords and fiducialCoords joined by "@@" lines).
const std::vector<std::string>& target_names();

/// Seed inputs made in code (a real checkpoint of the run "checkpoint" resumes); may be empty.
std::vector<std::string> generated_seeds(const std::string& target);

/// Runs one input through `target`. Bad input must end in InputError (caught here); anything
/// else (another exception, a crash, a sanitizer report, a broken invariant) escapes or aborts.
void run_one(const std::string& target, const uint8_t* data, size_t size);

}  // namespace fibertwin::fuzz
