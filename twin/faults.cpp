#include "twin/faults.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "models/error.h"
#include "models/input_file.h"
#include "models/json_integer.h"

namespace fibertwin {

namespace {

int parse_joint(const std::string& s, const std::string& where) {
  if (s == "alpha" || s == "0") return 0;
  if (s == "beta" || s == "1") return 1;
  throw InputError(where + ": joint '" + s + "': expected alpha or beta", ExitCode::kUsage);
}

double parse_number(const std::string& s, const std::string& where) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != s.size() || !std::isfinite(v))
    throw InputError(where + ": '" + s + "' is not a number", ExitCode::kUsage);
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::stringstream in(s);
  std::string part;
  while (std::getline(in, part, sep)) parts.push_back(part);
  return parts;
}

// Everything the readers know of a kind, in Fault::Kind order: its name (the file's "kind"),
// its flag and the flag's form, and the keys a file entry takes besides "kind" and "id".
struct KindInfo {
  Fault::Kind kind;
  const char* name;
  const char* flag;
  const char* form;
  std::set<std::string> keys;
};
const KindInfo kKinds[] = {
    {Fault::Kind::kStuck, "stuck", "--stuck", "ID:JOINT:T", {"joint", "t_s"}},
    {Fault::Kind::kDisabled, "disabled", "--disable", "ID", {}},
    {Fault::Kind::kSlow, "slow", "--slow", "ID:FRACTION", {"fraction"}},
    {Fault::Kind::kDropped, "dropped", "--drop", "ID:PROBABILITY", {"probability", "t_s"}},
    {Fault::Kind::kDelayed, "delayed", "--delay", "ID:SECONDS", {"delay_s", "t_s"}}};

const KindInfo& info(Fault::Kind kind) {
  const KindInfo& k = kKinds[static_cast<int>(kind)];
  FIBERTWIN_DEMAND(k.kind == kind, "faults: kKinds is not in Fault::Kind order");
  return k;
}

// The one place the value ranges live: for flags and files alike. `where` names the source.
void check_values(const Fault& f, const std::string& where, ExitCode code) {
  if (!(f.t_s >= 0) || !std::isfinite(f.t_s))
    throw InputError(where + ": the time must be >= 0", code);
  if (!(f.fraction >= 0 && f.fraction <= 1))
    throw InputError(where + ": the fraction must be in [0, 1]", code);
  if (!(f.probability >= 0 && f.probability <= 1))
    throw InputError(where + ": the probability must be in [0, 1]", code);
  if (!(f.delay_s >= 0 && f.delay_s <= 3600))
    throw InputError(where + ": the delay must be in [0, 3600] s", code);
}

}  // namespace

const char* fault_kind_name(Fault::Kind kind) {
  return info(kind).name;
}

Fault parse_fault_flag(Fault::Kind kind, const std::string& text) {
  const std::string where = std::string(info(kind).flag) + " " + text;
  const std::vector<std::string> p = split(text, ':');
  const size_t expected = kind == Fault::Kind::kStuck ? 3 : kind == Fault::Kind::kDisabled ? 1 : 2;
  if (p.size() != expected)
    throw InputError(where + ": expected " + info(kind).form, ExitCode::kUsage);
  Fault f;
  f.kind = kind;
  const double id = parse_number(p[0], where);
  if (id != std::floor(id) || std::abs(id) > 2e9)
    throw InputError(where + ": the id must be an integer", ExitCode::kUsage);
  f.id = static_cast<int>(id);
  if (kind == Fault::Kind::kStuck) {
    f.joint = parse_joint(p[1], where);
    f.t_s = parse_number(p[2], where);
  }
  if (kind == Fault::Kind::kSlow) f.fraction = parse_number(p[1], where);
  if (kind == Fault::Kind::kDropped) f.probability = parse_number(p[1], where);
  if (kind == Fault::Kind::kDelayed) f.delay_s = parse_number(p[1], where);
  check_values(f, where, ExitCode::kUsage);
  return f;
}

std::vector<Fault> read_faults(const std::string& path) {
  const std::string text = read_input_file(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, 0, std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("faults") || !j["faults"].is_array())
    throw InputError(path, 0, "expected {\"faults\": [...]}");
  std::vector<Fault> faults;
  int k = 0;
  for (const auto& e : j["faults"]) {
    const std::string where = path + ": faults[" + std::to_string(k++) + "]";
    try {
      if (!e.is_object()) throw InputError(where + ": expected an object");
      const std::string kind = e.at("kind").get<std::string>();
      const KindInfo* found = nullptr;
      for (const KindInfo& candidate : kKinds)
        if (kind == candidate.name) found = &candidate;
      if (!found)
        throw InputError(where + ": kind '" + kind +
                         "': expected stuck, disabled, slow, dropped or delayed");
      Fault f;
      f.kind = found->kind;
      for (const auto& [key, value] : e.items())
        if (key != "kind" && key != "id" && !found->keys.count(key))
          throw InputError(where + ": unknown key '" + key + "' for a " + kind + " fault");
      f.id = json_integer<int>(e.at("id"), where + ": id");
      if (f.kind == Fault::Kind::kStuck) {
        f.joint = parse_joint(e.at("joint").get<std::string>(), where);
        f.t_s = e.at("t_s").get<double>();
      }
      if (f.kind == Fault::Kind::kDropped || f.kind == Fault::Kind::kDelayed)
        f.t_s = e.value("t_s", 0.0);
      if (f.kind == Fault::Kind::kSlow) f.fraction = e.at("fraction").get<double>();
      if (f.kind == Fault::Kind::kDropped) f.probability = e.at("probability").get<double>();
      if (f.kind == Fault::Kind::kDelayed) f.delay_s = e.at("delay_s").get<double>();
      check_values(f, where, ExitCode::kBadInput);
      faults.push_back(f);
    } catch (const nlohmann::json::exception& ex) {
      throw InputError(where + ": " + ex.what());
    }
  }
  return faults;
}

}  // namespace fibertwin
