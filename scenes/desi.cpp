#include "scenes/desi.h"

#include <fstream>
#include <map>
#include <numbers>
#include <sstream>

#include "models/error.h"
#include "models/input_file.h"
#include "models/units.h"
#include "scenes/internal/csv.h"

namespace fibertwin {

namespace {
// The phi hard stop on the retracted side (deg): the model's beta max; the range runs down from it.
constexpr double kPhiMaxDeg = 185.0;

// desimeter's NOTES cells may be "quoted, with commas": turn those commas into ';' so that the
// strict reader (which knows no quotes) sees the right number of cells.
csv::Table read_quoted_csv(const std::string& path) {
  std::string s = read_input_file(path);
  bool quoted = false;
  for (char& c : s) {
    if (c == '"')
      quoted = !quoted;
    else if (c == '\n')
      quoted = false;
    else if (quoted && c == ',')
      c = ';';
  }
  return csv::Table::parse(s, path);
}

struct Calibration {
  std::string time;
  long line = 0;
  double r1 = 0, r2 = 0, offset_t = 0, range_t = 0, range_p = 0;
  bool nonfunctional = false;
};

bool parse_bool(const csv::Table& t, const csv::Row& row, int c) {
  const std::string& v = t.text(row, c);
  if (v == "True" || v == "true" || v == "1") return true;
  if (v == "False" || v == "false" || v == "0" || v.empty()) return false;
  throw InputError(t.origin(), row.line, "expected True or False, got '" + v + "'");
}

std::map<long, Calibration> read_calibration(const std::string& path) {
  const csv::Table t = read_quoted_csv(path);
  const int c_loc = t.column("location", true), c_time = t.column("time_recorded", true);
  const int c_r1 = t.column("length_r1", true), c_r2 = t.column("length_r2", true);
  const int c_ot = t.column("offset_t", true), c_rt = t.column("physical_range_t", true);
  const int c_rp = t.column("physical_range_p", true);
  const int c_nf = t.column("device_classified_nonfunctional", true);
  std::map<long, Calibration> by_location;
  for (const csv::Row& row : t.rows()) {
    Calibration c;
    c.time = t.text(row, c_time);
    c.line = row.line;
    c.r1 = t.number(row, c_r1), c.r2 = t.number(row, c_r2);
    c.offset_t = t.number(row, c_ot), c.range_t = t.number(row, c_rt),
    c.range_p = t.number(row, c_rp);
    c.nonfunctional = parse_bool(t, row, c_nf);
    // ISO 8601 times with the same zone compare as text; the newest row wins.
    auto [it, fresh] = by_location.emplace(t.integer(row, c_loc), c);
    if (!fresh && it->second.time < c.time) it->second = c;
  }
  return by_location;
}

}  // namespace

Layout read_desi_layout(const std::string& metrology, const std::string& calibration) {
  const csv::Table t = read_quoted_csv(metrology);
  const int c_type = t.column("DEVICE_TYPE", true), c_x = t.column("X_FP", true),
            c_y = t.column("Y_FP", true);
  const int c_loc = t.column("LOCATION", true);
  const std::map<long, Calibration> calib =
      calibration.empty() ? std::map<long, Calibration>() : read_calibration(calibration);
  Layout layout;
  layout.origin = metrology;
  std::map<long, long> seen;
  for (const csv::Row& row : t.rows()) {
    if (t.text(row, c_type) != "POS") continue;
    const long location = t.integer(row, c_loc);
    if (auto [it, fresh] = seen.emplace(location, row.line); !fresh)
      throw InputError(metrology, row.line,
                       "duplicate POS LOCATION " + std::to_string(location) + " (first on line " +
                           std::to_string(it->second) + ")");
    LayoutEntry e;
    e.line = row.line;
    e.id = static_cast<int>(location);
    e.base = Vec2(t.number(row, c_x), t.number(row, c_y));
    if (auto it = calib.find(location); it != calib.end()) {
      const Calibration& c = it->second;
      e.arm.alpha_length = c.r1;
      e.arm.beta_length = c.r2;
      e.orient = c.offset_t * kRadPerDeg;
      e.arm.alpha_min = -0.5 * c.range_t * kRadPerDeg;
      e.arm.alpha_max = 0.5 * c.range_t * kRadPerDeg;
      e.arm.beta_min = (kPhiMaxDeg - c.range_p) * kRadPerDeg;
      e.arm.beta_max = kPhiMaxDeg * kRadPerDeg;
      e.enabled = !c.nonfunctional;
    }
    layout.positioners.push_back(e);
  }
  if (layout.positioners.empty())
    throw InputError(metrology, 0, "no POS rows: not a DESI fp-metrology table");
  return layout;
}

}  // namespace fibertwin
