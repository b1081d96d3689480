#include "scenes/recorded.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/input_file.h"
#include "models/json_integer.h"
#include "models/units.h"
#include "scenes/atomic_file.h"
#include "scenes/format.h"

namespace fibertwin {

namespace {
using Json = nlohmann::ordered_json;
constexpr const char* kFormat = "fibertwin-field/1";

bool is_shared(const std::string& p) {
  return p.rfind("shared:", 0) == 0;
}

// Checks that `object` has only `allowed` keys (style.md: a misspelt key is a wrong plan).
void only_keys(const std::string& path, const Json& object, const char* where,
               const std::set<std::string>& allowed) {
  if (!object.is_object())
    throw InputError(path, 0, std::string(where) + ": expected a JSON object");
  for (const auto& [key, value] : object.items())
    if (!allowed.count(key))
      throw InputError(path, 0, std::string(where) + ": unknown key '" + key + "'");
}

template <typename T>
T get(const std::string& path, const Json& object, const char* key, const char* where) {
  const std::string name = path + ": " + where + "." + key;
  try {
    const Json& v = object.at(key);
    if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
      return json_integer<T>(v, name);
    } else if constexpr (std::is_same_v<T, std::vector<int>>) {
      if (!v.is_array()) throw InputError(name + ": expected an array of integers");
      std::vector<int> out;
      for (const Json& item : v) out.push_back(json_integer<int>(item, name));
      return out;
    } else {
      return v.get<T>();
    }
  } catch (const Json::exception& e) {
    throw InputError(path, 0, std::string(where) + "." + key + ": " + e.what());
  }
}

// A required object member, named in the error when it is missing.
const Json& member(const std::string& path, const Json& object, const char* key) {
  if (!object.contains(key)) throw InputError(path, 0, std::string("missing \"") + key + "\"");
  return object.at(key);
}

RecordedOutcome parse_outcome(const std::string& path, const Json& o) {
  only_keys(path, o, "outcome",
            {"positioners", "targets", "converged", "unconverged_ids", "makespan_s",
             "min_clearance_mm", "steps", "check", "twin", "digest"});
  RecordedOutcome r;
  r.positioners = get<int>(path, o, "positioners", "outcome");
  r.targets = get<int>(path, o, "targets", "outcome");
  r.converged = get<int>(path, o, "converged", "outcome");
  r.unconverged_ids = get<std::vector<int>>(path, o, "unconverged_ids", "outcome");
  r.makespan_s = get<double>(path, o, "makespan_s", "outcome");
  r.min_clearance_mm = get<std::map<std::string, double>>(path, o, "min_clearance_mm", "outcome");
  r.steps = get<int>(path, o, "steps", "outcome");
  r.check = get<std::string>(path, o, "check", "outcome");
  r.twin = get<std::string>(path, o, "twin", "outcome");
  r.digest = get<std::string>(path, o, "digest", "outcome");
  return r;
}
}  // namespace

bool RecordedField::needs_shared_data() const {
  return is_shared(layout) || is_shared(calibration) || is_shared(targets) || is_shared(black_dots);
}

RecordedField read_recorded_field(const std::string& path) {
  const std::string text = read_input_file(path);
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::exception& e) {
    throw InputError(path, 0, std::string("not valid JSON: ") + e.what());
  }
  only_keys(path, j, "field",
            {"format", "description", "model", "layout", "targets", "params", "twin", "outcome"});
  if (get<std::string>(path, j, "format", "field") != kFormat)
    throw InputError(path, 0, std::string("format: expected \"") + kFormat + "\"");
  RecordedField f;
  f.path = path;
  f.name = std::filesystem::path(path).stem().string();
  if (j.contains("description")) f.description = get<std::string>(path, j, "description", "field");
  f.model = get<std::string>(path, j, "model", "field");
  const Json& layout = member(path, j, "layout");
  only_keys(path, layout, "layout", {"hex", "path", "calibration"});
  if (layout.contains("hex") == layout.contains("path"))
    throw InputError(path, 0, "layout: give exactly one of \"hex\" and \"path\"");
  if (layout.contains("hex")) f.hex = get<int>(path, layout, "hex", "layout");
  if (layout.contains("path")) f.layout = get<std::string>(path, layout, "path", "layout");
  if (layout.contains("calibration"))
    f.calibration = get<std::string>(path, layout, "calibration", "layout");
  if (f.hex < 0) throw InputError(path, 0, "layout.hex: expected a positive count");
  const Json& targets = member(path, j, "targets");
  only_keys(path, targets, "targets",
            {"random_seed", "fill", "open_parities", "path", "black_dots"});
  if (targets.contains("random_seed") == targets.contains("path"))
    throw InputError(path, 0, "targets: give exactly one of \"random_seed\" and \"path\"");
  if (targets.contains("random_seed"))
    f.random_seed = get<uint64_t>(path, targets, "random_seed", "targets");
  if (targets.contains("fill")) f.fill = get<double>(path, targets, "fill", "targets");
  if (targets.contains("open_parities"))
    f.open_parities = get<bool>(path, targets, "open_parities", "targets");
  if (targets.contains("path")) f.targets = get<std::string>(path, targets, "path", "targets");
  if (targets.contains("black_dots"))
    f.black_dots = get<std::string>(path, targets, "black_dots", "targets");
  if (!(f.fill >= 0 && f.fill <= 1))
    throw InputError(path, 0, "targets.fill: expected a share in [0, 1]");
  if (j.contains("params"))
    f.params = get<std::map<std::string, double>>(path, j, "params", "field");
  if (j.contains("twin")) f.twin = get<bool>(path, j, "twin", "field");
  if (j.contains("outcome") && !j.at("outcome").is_null())
    f.outcome = parse_outcome(path, j.at("outcome"));
  return f;
}

void write_recorded_field(const RecordedField& f) {
  Json j;
  j["format"] = kFormat;
  if (!f.description.empty()) j["description"] = f.description;
  j["model"] = f.model;
  Json layout = Json::object();
  if (f.hex > 0)
    layout["hex"] = f.hex;
  else
    layout["path"] = f.layout;
  if (!f.calibration.empty()) layout["calibration"] = f.calibration;
  j["layout"] = layout;
  Json targets = Json::object();
  if (f.random_seed) {
    targets["random_seed"] = *f.random_seed;
    targets["fill"] = f.fill;
    if (f.open_parities) targets["open_parities"] = true;
  } else {
    targets["path"] = f.targets;
  }
  if (!f.black_dots.empty()) targets["black_dots"] = f.black_dots;
  j["targets"] = targets;
  j["params"] = Json(f.params);
  j["twin"] = f.twin;
  if (f.outcome) {
    const RecordedOutcome& o = *f.outcome;
    Json out;
    out["positioners"] = o.positioners;
    out["targets"] = o.targets;
    out["converged"] = o.converged;
    out["unconverged_ids"] = o.unconverged_ids;
    out["makespan_s"] = o.makespan_s;
    out["min_clearance_mm"] = Json(o.min_clearance_mm);
    out["steps"] = o.steps;
    out["check"] = o.check;
    out["twin"] = o.twin;
    out["digest"] = o.digest;
    j["outcome"] = out;
  }
  write_file_atomically(f.path, [&](std::ostream& out) { out << j.dump(2) << "\n"; });
}

std::vector<std::string> list_recorded_fields(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec))
    if (entry.path().extension() == ".json") out.push_back(entry.path().string());
  if (ec) throw InputError(dir, 0, "cannot list the recorded fields: " + ec.message());
  std::sort(out.begin(), out.end());
  return out;
}

std::string resolve_field_path(const RecordedField& field, const std::string& path,
                               const std::string& shared_data_dir) {
  if (is_shared(path)) return (std::filesystem::path(shared_data_dir) / path.substr(7)).string();
  if (std::filesystem::path(path).is_absolute()) return path;
  return (std::filesystem::path(field.path).parent_path() / path).string();
}

uint64_t trajectory_digest(const Trajectory& tr, const Layout& layout) {
  uint64_t h = 14695981039346656037ull;  // FNV-1a offset basis
  auto feed = [&h](const std::string& s) {
    for (const char c : s) {
      h ^= static_cast<unsigned char>(c);
      h *= 1099511628211ull;  // FNV prime
    }
  };
  for (size_t i = 0; i < tr.positioners; ++i)
    for (size_t k = 0; k < tr.samples(); ++k) {
      const JointPose p = tr.pose(k, i);
      feed(std::to_string(layout.positioners[i].id) + ',' + fixed(tr.times[k], 3) + ',' +
           fixed(p.alpha * kDegPerRad, 3) + ',' + fixed(p.beta * kDegPerRad, 3) + '\n');
    }
  return h;
}

std::string digest_hex(uint64_t digest) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(digest));
  return buffer;
}

}  // namespace fibertwin
