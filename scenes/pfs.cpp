#include "scenes/pfs.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "models/error.h"
#include "models/input_file.h"
#include "models/units.h"
#include "scenes/internal/csv.h"

namespace fibertwin {

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// pfs_utils' tables are whitespace-separated with a header line (`\cob ...` or ` fid ...`, which
// fiducials.txt repeats before each field's block): rewritten line for line as CSV, repeated
// headers blank, so that the strict reader's messages keep the file's lines.
csv::Table read_whitespace_table(const std::string& path) {
  const std::string text = read_input_file(path);
  std::string out;
  size_t begin = 0;
  bool header = true;
  std::vector<std::string> header_cells;
  while (begin <= text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(begin, end - begin);
    std::vector<std::string> cells = csv::split_whitespace(line);
    if (header && !cells.empty()) {
      if (!cells.front().empty() && cells.front().front() == '\\') cells.front().erase(0, 1);
      header = false;
      header_cells = cells;
    } else if (cells == header_cells) {
      cells.clear();
    }
    for (size_t k = 0; k < cells.size(); ++k) {
      if (k) out += ',';
      out += cells[k];
    }
    out += '\n';
    if (end == text.size()) break;
    begin = end + 1;
  }
  return csv::Table::parse(out, path);
}

// A cobra's number in column `name` (index `column`; 1 to kPfsFiducialIdBase - 1), once per file
// (`seen`); `what` the row holds ("cobra", "dot"), for the message.
int read_cobra_number(const csv::Table& t, const csv::Row& row, int column, const char* name,
                      const char* what, std::map<int, long>& seen) {
  const long n = t.integer(row, column);
  const std::string where = std::string("column '") + name + "': ";
  if (n < 1 || n >= kPfsFiducialIdBase)
    throw InputError(t.origin(), row.line, where + std::to_string(n) + " is not a cobra number");
  if (auto [it, fresh] = seen.emplace(static_cast<int>(n), row.line); !fresh)
    throw InputError(t.origin(), row.line,
                     where + what + " " + std::to_string(n) + " again (first on line " +
                         std::to_string(it->second) + ")");
  return static_cast<int>(n);
}

LayoutEntry fiducial(int number, Vec2 position, long line) {
  LayoutEntry e;
  e.id = kPfsFiducialIdBase + number;
  e.base = position;
  e.enabled = false;
  e.obstacle_radius = kPfsFiducialRadiusMm;
  e.line = line;
  return e;
}

}  // namespace

bool is_pfs_fibermap(const std::string& path) {
  return ends_with(path, "grandfibermap.txt");
}

namespace {

// cobraInterference_*.csv: per listed cobra, its keep-out (empty limits: unconstrained).
void read_interference(const csv::Table& f, Layout& layout) {
  const std::string& path = f.origin();
  const int c_id = f.column("cobra_id", true), c_1 = f.column("theta_limit_1", true),
            c_2 = f.column("theta_limit_2", true), c_phi = f.column("max_phi_angle", true);
  std::map<int, LayoutEntry*> cobra;
  for (LayoutEntry& e : layout.positioners)
    if (!e.obstacle_radius) cobra[e.id] = &e;
  for (const csv::Row& row : f.rows()) {
    const long id = f.integer(row, c_id);
    const int empty =
        f.text(row, c_1).empty() + f.text(row, c_2).empty() + f.text(row, c_phi).empty();
    if (empty == 3) continue;
    if (empty != 0)
      throw InputError(path, row.line,
                       "cobra " + std::to_string(id) +
                           ": give theta_limit_1, theta_limit_2 and max_phi_angle, or none");
    auto it = cobra.find(static_cast<int>(id));
    if (it == cobra.end())
      throw InputError(
          path, row.line,
          "column 'cobra_id': cobra " + std::to_string(id) + " is not in the fibermap");
    const double phi = f.number(row, c_phi);
    if (!(phi >= 0 && phi <= 180))
      throw InputError(path, row.line, "column 'max_phi_angle': expected 0 to 180 deg");
    it->second->keep_out = KeepOut{f.number(row, c_1) * kRadPerDeg, f.number(row, c_2) * kRadPerDeg,
                                   (180 - phi) * kRadPerDeg};
  }
}

}  // namespace

Layout read_pfs_layout(const std::string& fibermap, const std::vector<std::string>& extra) {
  const csv::Table t = read_whitespace_table(fibermap);
  const int c_cob = t.column("cob", true), c_x = t.column("x", true), c_y = t.column("y", true);
  Layout layout;
  layout.origin = fibermap;
  std::map<int, long> seen;
  for (const csv::Row& row : t.rows()) {
    if (t.text(row, c_cob) == "-") continue;  // an engineering fibre or an empty hole
    LayoutEntry e;
    e.id = read_cobra_number(t, row, c_cob, "cob", "cobra", seen);
    e.base = Vec2(t.number(row, c_x), t.number(row, c_y));
    e.line = row.line;
    layout.positioners.push_back(e);
  }
  if (layout.positioners.empty()) throw InputError(fibermap, 0, "no cobras");

  // The nominal fiducials beside the fibermap, then the measured positions over them.
  std::map<int, LayoutEntry> by_number;
  const std::string nominal =
      (std::filesystem::path(fibermap).parent_path() / "fiducials.txt").string();
  if (std::filesystem::exists(nominal)) {
    const csv::Table f = read_whitespace_table(nominal);
    const int c_fid = f.column("fid", true), c_fx = f.column("x", true), c_fy = f.column("y", true);
    for (const csv::Row& row : f.rows()) {
      const long number = f.integer(row, c_fid);
      if (number < 1 || number > 100000)
        throw InputError(nominal, row.line,
                         "column 'fid': " + std::to_string(number) + " is out of range");
      by_number[static_cast<int>(number)] = fiducial(
          static_cast<int>(number), Vec2(f.number(row, c_fx), f.number(row, c_fy)), row.line);
    }
  }
  std::vector<csv::Table> interference;
  for (const std::string& file : extra) {
    csv::Table f = csv::Table::read(file);
    if (f.column("cobra_id", false) >= 0) {
      interference.push_back(std::move(f));
      continue;
    }
    if (f.column("fiducialId", false) < 0)
      throw InputError(file, f.header_line(),
                       "expected a PFS fiducial_positions_*.csv (column 'fiducialId') or a "
                       "cobraInterference_*.csv (column 'cobra_id')");
    const std::string& fiducials = file;
    const int c_fid = f.column("fiducialId", true), c_fx = f.column("x_mm", true),
              c_fy = f.column("y_mm", true);
    for (const csv::Row& row : f.rows()) {
      const long number = f.integer(row, c_fid);
      if (number < 1 || number > 100000)
        throw InputError(fiducials, row.line,
                         "column 'fiducialId': " + std::to_string(number) + " is out of range");
      // A fiducial without a measured position (four of 96 in 2024-05-13) keeps its nominal
      // one; one without either is not known to exist.
      if (f.text(row, c_fx).empty() && f.text(row, c_fy).empty()) continue;
      by_number[static_cast<int>(number)] = fiducial(
          static_cast<int>(number), Vec2(f.number(row, c_fx), f.number(row, c_fy)), row.line);
    }
  }
  // The obstacles' lines are of their own files: a message names the layout's origin, so the
  // line is only given for the fibermap's own rows.
  for (auto& [number, e] : by_number) {
    e.line = 0;
    layout.positioners.push_back(e);
  }
  for (const csv::Table& f : interference) read_interference(f, layout);
  return layout;
}

std::vector<BlackDot> read_black_dots(const std::string& path) {
  const csv::Table t = csv::Table::read(path);
  const int c_id = t.column("spotId", true), c_x = t.column("x", true), c_y = t.column("y", true);
  const int c_r = t.column("r", true);
  std::vector<BlackDot> dots;
  std::map<int, long> seen;
  for (const csv::Row& row : t.rows()) {
    const int id = read_cobra_number(t, row, c_id, "spotId", "dot", seen);
    if (!(t.number(row, c_r) > 0))
      throw InputError(path, row.line, "column 'r': expected a radius > 0 mm");
    dots.push_back({id, Vec2(t.number(row, c_x), t.number(row, c_y))});
  }
  return dots;
}

TargetSet park_behind_dots(const std::vector<BlackDot>& dots, const Model& model,
                           const Layout& layout, TargetSet targets,
                           std::vector<Skipped>* unparked) {
  std::map<int, const LayoutEntry*> entry;
  for (const LayoutEntry& e : layout.positioners) entry[e.id] = &e;
  std::map<int, bool> has_target;
  double lowest = 0;
  for (const Target& g : targets.targets) {
    has_target[g.id] = true;
    lowest = std::min(lowest, g.priority);
  }
  for (const BlackDot& d : dots) {
    auto it = entry.find(d.id);
    if (it == entry.end() || !it->second->enabled || has_target.count(d.id)) continue;
    // The arm as make_scene builds it (its measured lengths and ranges, its keep-out).
    const LayoutEntry& e = *it->second;
    const Arm arm = layout_arm(model, e, layout.origin);
    bool reachable = false;
    for (Parity parity : {Parity::kR, Parity::kL})
      if (auto pose = inverse_kinematics(arm, d.center, parity, model.alpha.datum))
        reachable = reachable || !in_keep_out(arm, *pose);
    if (!reachable) {
      if (unparked)
        unparked->push_back({d.id, "target",
                             "its black dot is beyond the hard stops or inside its keep-out: it "
                             "holds",
                             ""});
      continue;
    }
    Target g;
    g.id = d.id;
    g.position = d.center;
    g.priority = lowest - 1;  // line 0: the set's origin is the other targets' file
    targets.targets.push_back(g);
  }
  return targets;
}

}  // namespace fibertwin
