// Recorded fields (docs/formats.md, "Recorded fields and regress"): one JSON manifest per field
// naming the model, the layout, the targets and the planner parameter overrides, with the
// outcome stored at the last reviewed `fibertwin regress --update`.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "scenes/trajectory.h"

namespace fibertwin {

/// What a replay produced, as stored in (and compared with) a manifest.
struct RecordedOutcome {
  int positioners = 0, targets = 0, converged = 0;
  std::vector<int> unconverged_ids;  ///< targeted positioners that did not converge
  double makespan_s = 0;
  std::map<std::string, double> min_clearance_mm;  ///< per layer name
  int steps = 0;
  std::string check;   ///< "ok" or "N collisions, M violations" (the swept checker)
  std::string twin;    ///< "clean", "N contacts" or "not run"
  std::string digest;  ///< trajectory_digest as 16 hex digits
};

struct RecordedField {
  std::string path;  ///< the manifest file
  std::string name;  ///< its stem
  std::string description;
  std::string model = "moons";
  int hex = 0;              ///< > 0: a generated hex layout of this many positioners
  std::string layout;       ///< else a layout path ("shared:..." or relative to the manifest)
  std::string calibration;  ///< optional second layout file (DESI calibration)
  std::optional<uint64_t> random_seed;  ///< a generated random field with this seed
  double fill = 1.0;
  bool open_parities = false;
  std::string targets;     ///< else a target path
  std::string black_dots;  ///< optional (PFS): the cobras left without a target park behind them
  std::map<std::string, double> params;  ///< planner parameter overrides (PlannerParams names)
  bool twin = false;  ///< replay in the Bullet twin (small fields only: it is slow)
  std::optional<RecordedOutcome> outcome;  ///< empty until the first --update

  /// Does it read ../shared/data?
  bool needs_shared_data() const;
};

/// Reads a manifest; unknown keys and bad values throw InputError naming the file and key.
RecordedField read_recorded_field(const std::string& path);
/// Rewrites the manifest with `field.outcome`, atomically.
void write_recorded_field(const RecordedField& field);
/// The manifests (*.json) of a directory, sorted by name.
std::vector<std::string> list_recorded_fields(const std::string& dir);

/// Resolves a manifest path: "shared:REL" is REL under `shared_data_dir`; a relative path is
/// relative to the manifest's directory.
std::string resolve_field_path(const RecordedField& field, const std::string& path,
                               const std::string& shared_data_dir);

/// 64-bit FNV-1a over the trajectory as text, times and angles rounded to 1e-3 s and 1e-3 deg:
/// stable across compilers and thread counts, changed by any real change of the motion.
uint64_t trajectory_digest(const Trajectory& trajectory, const Layout& layout);
std::string digest_hex(uint64_t digest);

}  // namespace fibertwin
