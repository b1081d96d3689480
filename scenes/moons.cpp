#include "scenes/moons.h"

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <regex>
#include <sstream>

#include "models/error.h"
#include "models/input_file.h"
#include "models/units.h"
#include "scenes/format.h"
#include "scenes/internal/csv.h"

namespace fibertwin {

namespace {
constexpr double kNoTargetRadius = 1e5;  // mm

std::string read_text(const std::string& path) {
  std::string s = read_input_file(path);
  // Real lines are under 150 bytes; a short cap also bounds std::regex's recursion per line.
  check_line_lengths(s, path, 4096);
  return s;
}

Vec2 polar(double r, double theta_deg) {
  return Vec2(r * std::cos(theta_deg * kRadPerDeg), r * std::sin(theta_deg * kRadPerDeg));
}

struct PafPositioner {
  std::map<std::string, std::string> values;
  std::map<std::string, long> lines;
};

double paf_number(const std::string& path, const PafPositioner& p, int id, const std::string& key) {
  auto it = p.values.find(key);
  if (it == p.values.end())
    throw InputError(path, 0, "positioner " + std::to_string(id) + ": missing " + key);
  double v = 0;
  if (!csv::parse_double(it->second, &v))
    throw InputError(path, p.lines.at(key),
                     key + ": expected a finite number, got '" + it->second + "'");
  return v;
}
}  // namespace

Layout read_moons_configuration(const std::string& path, const Model& model) {
  const std::string text = read_text(path);
  // Lines of the form `INS.POS12.RFOCAL   25.25870; # comment` (and INS.FIBRE12.*).
  static const std::regex entry(R"(^\s*INS\.(POS|FIBRE)(\d+)\.([A-Z]+)\s+("[^"]*"|[^;\s]+)\s*;)");
  std::map<int, PafPositioner> units;
  std::istringstream in(text);
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::smatch m;
    if (!std::regex_search(line, m, entry)) continue;
    // At most 8 digits: std::stoi would throw out_of_range (a crash found in review).
    if (m[2].length() > 8)
      throw InputError(path, number, "positioner number '" + m[2].str() + "' is out of range");
    const int id = std::stoi(m[2].str());
    std::string value = m[4].str();
    if (value.size() >= 2 && value.front() == '"') value = value.substr(1, value.size() - 2);
    const std::string key = m[1].str() + "." + m[3].str();
    PafPositioner& p = units[id];
    if (!p.values.emplace(key, value).second)
      throw InputError(path, number,
                       "INS." + m[1].str() + m[2].str() + "." + m[3].str() + " given twice");
    p.lines[key] = number;
  }
  Layout layout;
  layout.origin = path;
  for (const auto& [id, p] : units) {
    if (p.values.count("POS.RFOCAL") == 0) continue;  // a FIBRE entry without its positioner
    LayoutEntry e;
    e.id = id;
    e.line = p.lines.at("POS.RFOCAL");
    e.base = polar(paf_number(path, p, id, "POS.RFOCAL"), paf_number(path, p, id, "POS.THFOCAL"));
    if (p.values.count("POS.ORIENT")) e.orient = paf_number(path, p, id, "POS.ORIENT") * kRadPerDeg;
    if (auto it = p.values.find("POS.LOCK"); it != p.values.end()) e.enabled = it->second != "T";
    // INS.FIBREn is the "default or locked" fibre position: a locked unit sits there (and never
    // moves); an unlocked one starts at the model's datum. (The 2015 test-case files give
    // unlocked units default positions that belong to other units, e.g. FIBRE1 of the 19-unit
    // grid is unit 2's.) Given in focal-plane coordinates (2016) or relative to the base (2015).
    if (!e.enabled && p.values.count("FIBRE.RFOCAL")) {
      const Vec2 given =
          polar(paf_number(path, p, id, "FIBRE.RFOCAL"), paf_number(path, p, id, "FIBRE.THFOCAL"));
      const Arm arm = make_arm(model, e.base, e.orient);
      const JointPose datum{model.alpha.datum, model.beta.datum};
      const Vec2 relative = e.base + given;
      std::optional<JointPose> pose;
      for (const Vec2& fibre : {given, relative})
        if (!pose && (fiber_position(arm, datum) - fibre).norm() <= 0.01) pose = datum;
      for (const Vec2& fibre : {given, relative})
        if (!pose) pose = inverse_kinematics(arm, fibre, Parity::kR, datum.alpha);
      if (!pose)
        throw InputError(path, p.lines.at("FIBRE.RFOCAL"),
                         "positioner " + std::to_string(id) +
                             ": the locked fibre position is outside its patrol annulus");
      if (pose->alpha != datum.alpha || pose->beta != datum.beta) e.start = *pose;
    }
    layout.positioners.push_back(e);
  }
  if (layout.positioners.empty())
    throw InputError(path, 0, "no INS.POSn.RFOCAL entries: not a MOONS positioner configuration");
  return layout;
}

TargetSet read_moons_targets(const std::string& path, const Layout& layout) {
  const std::string text = read_text(path);
  TargetSet set;
  set.origin = path;
  // Positioners by base position, on a 0.1 mm grid, for the lines that give r_pos, theta_pos.
  auto key = [](const Vec2& p) {
    return std::make_pair(static_cast<long>(std::lround(p.x() * 10)),
                          static_cast<long>(std::lround(p.y() * 10)));
  };
  std::map<std::pair<long, long>, std::vector<int>> by_cell;
  std::map<int, int> by_id;
  for (size_t i = 0; i < layout.positioners.size(); ++i) {
    by_cell[key(layout.positioners[i].base)].push_back(static_cast<int>(i));
    by_id[layout.positioners[i].id] = static_cast<int>(i);
  }
  auto find_by_base = [&](const Vec2& base, long line) {
    // Beyond a kilometre no positioner can match; and the grid key (and key + 1) must not
    // overflow a long (a UBSan report from fuzz_moons_targets).
    const bool near = std::abs(base.x()) < 1e6 && std::abs(base.y()) < 1e6;
    const auto [cx, cy] = near ? key(base) : std::make_pair(0L, 0L);
    int best = -1;
    double best_d = 0.05;  // mm: the files round r and theta to 5 digits
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        auto it = by_cell.find({cx + dx, cy + dy});
        if (!near || it == by_cell.end()) continue;
        for (int i : it->second) {
          const double d = (layout.positioners[i].base - base).norm();
          if (d < best_d) best_d = d, best = i;
        }
      }
    if (best < 0)
      throw InputError(path, line,
                       "no positioner of " + layout.origin + " at (" + fixed(base.x(), 3) + ", " +
                           fixed(base.y(), 3) + ") mm");
    return best;
  };
  auto parse = [&](const std::vector<std::string>& cells, size_t k, long line, const char* what) {
    double v = 0;
    if (!csv::parse_double(cells[k], &v))
      throw InputError(path, line,
                       std::string(what) + ": expected a finite number, got '" + cells[k] + "'");
    return v;
  };
  auto letter = [&](const std::string& s, long line) -> std::optional<Parity> {
    if (s == "R") return Parity::kR;
    if (s == "L") return Parity::kL;
    throw InputError(path, line, "parity: expected R or L, got '" + s + "'");
  };
  std::map<int, long> seen;
  std::istringstream in(text);
  std::string raw;
  long line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::vector<std::string> c = csv::split_whitespace(raw);
    if (c.empty() || c[0][0] == '#') continue;
    int index = -1;
    Target t;
    t.line = line;
    if (c.size() == 7) {
      index = find_by_base(polar(parse(c, 0, line, "r_pos"), parse(c, 1, line, "theta_pos")), line);
      // The 2016 allocations write r_target = 1e+06 (parity "0 0") for a positioner left
      // without a target.
      if (parse(c, 2, line, "r_target") >= kNoTargetRadius) continue;
      t.position = polar(parse(c, 2, line, "r_target"), parse(c, 3, line, "theta_target"));
      const std::string arg = c[4] + " " + c[5];
      if (arg == "0 1")
        t.parity = Parity::kR;
      else if (arg == "1 0")
        t.parity = Parity::kL;
      else if (arg != "0 0")
        throw InputError(path, line,
                         "parity arguments: expected '0 1', '1 0' or '0 0', got '" + arg + "'");
      t.priority = parse(c, 6, line, "priority");
    } else if (c.size() == 6) {
      index = find_by_base(polar(parse(c, 0, line, "r_pos"), parse(c, 1, line, "theta_pos")), line);
      t.position = polar(parse(c, 2, line, "r_target"), parse(c, 3, line, "theta_target"));
      t.parity = letter(c[4], line);
      t.priority = parse(c, 5, line, "priority");
    } else if (c.size() == 5) {
      const double id = parse(c, 0, line, "id");
      // Range first: casting a double beyond int is undefined (found by fuzz_moons_targets).
      const bool integral = id == std::floor(id) && std::abs(id) < 1e9;
      auto it = integral ? by_id.find(static_cast<int>(id)) : by_id.end();
      if (it == by_id.end())
        throw InputError(path, line,
                         "unknown positioner id '" + c[0] + "' (not in " + layout.origin + ")");
      index = it->second;
      t.position = polar(parse(c, 1, line, "r_target"), parse(c, 2, line, "theta_target"));
      t.parity = letter(c[3], line);
      t.priority = parse(c, 4, line, "priority");
    } else {
      throw InputError(
          path, line,
          "expected 5, 6 or 7 whitespace-separated fields (a MOONS target line), got " +
              std::to_string(c.size()));
    }
    t.id = layout.positioners[index].id;
    if (auto [it, fresh] = seen.emplace(t.id, line); !fresh)
      throw InputError(path, line,
                       "a second target for positioner " + std::to_string(t.id) +
                           " (first on line " + std::to_string(it->second) + ")");
    set.targets.push_back(t);
  }
  if (set.targets.empty()) throw InputError(path, 0, "no target lines");
  return set;
}

}  // namespace fibertwin
