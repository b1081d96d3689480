#include "scenes/trajectory.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <numbers>

#include "models/error.h"
#include "models/units.h"
#include "scenes/atomic_file.h"
#include "scenes/format.h"
#include "scenes/internal/csv.h"

namespace fibertwin {

std::vector<long> move_starts(const Trajectory& tr) {
  std::vector<long> first(tr.positioners, LONG_MAX);
  for (size_t k = 1; k < tr.samples(); ++k)
    for (size_t i = 0; i < tr.positioners; ++i)
      if (first[i] == LONG_MAX && tr.pose(k, i) != tr.pose(k - 1, i))
        first[i] = static_cast<long>(k) - 1;
  return first;
}

std::vector<long> move_ends(const Trajectory& tr) {
  std::vector<long> last(tr.positioners, 0);
  for (size_t k = 1; k < tr.samples(); ++k)
    for (size_t i = 0; i < tr.positioners; ++i)
      if (tr.pose(k, i) != tr.pose(k - 1, i)) last[i] = static_cast<long>(k);
  return last;
}

void end_with_last_move(Trajectory& tr) {
  long last = 0;
  for (long e : move_ends(tr)) last = std::max(last, e);
  tr.keep_samples(static_cast<size_t>(last) + 1);
}

Trajectory played_backwards(const Trajectory& t) {
  Trajectory out;
  out.positioners = t.positioners;
  const size_t n = t.positioners, m = t.samples();
  out.times.resize(m);
  out.alpha.resize(m * n);
  out.beta.resize(m * n);
  for (size_t k = 0; k < m; ++k) {
    out.times[k] = t.times[m - 1] - t.times[m - 1 - k];
    std::copy_n(t.alpha.begin() + (m - 1 - k) * n, n, out.alpha.begin() + k * n);
    std::copy_n(t.beta.begin() + (m - 1 - k) * n, n, out.beta.begin() + k * n);
  }
  return out;
}

void write_trajectory(const std::string& path, const Trajectory& tr, const Layout& layout) {
  std::vector<size_t> order(layout.positioners.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return layout.positioners[a].id < layout.positioners[b].id;
  });
  std::vector<std::string> times;
  for (double t : tr.times) times.push_back(fixed(t, 6));
  write_file_atomically(path, [&](std::ostream& out) {
    out << "id,t_s,alpha_deg,beta_deg\n";
    std::string line;
    for (size_t i : order) {
      const std::string id = std::to_string(layout.positioners[i].id);
      for (size_t k = 0; k < tr.samples(); ++k) {
        const JointPose p = tr.pose(k, i);
        line = id;
        line += ',';
        line += times[k];
        line += ',';
        line += fixed(p.alpha / kRadPerDeg, 6);
        line += ',';
        line += fixed(p.beta / kRadPerDeg, 6);
        line += '\n';
        out << line;
      }
    }
  });
}

Trajectory read_trajectory(const std::string& path, const Layout& layout) {
  const csv::Table t = csv::Table::read(path);
  const int c_id = t.column("id", true), c_t = t.column("t_s", true);
  const int c_a = t.column("alpha_deg", true), c_b = t.column("beta_deg", true);
  std::map<int, size_t> index;
  for (size_t i = 0; i < layout.positioners.size(); ++i) index[layout.positioners[i].id] = i;

  // Rows grouped by positioner, in file order.
  struct Sample {
    double t, a, b;
    long line;
  };
  std::vector<std::vector<Sample>> rows(layout.positioners.size());
  long previous_id = -1;
  std::vector<bool> done(layout.positioners.size(), false);
  for (const csv::Row& row : t.rows()) {
    const long id = t.integer(row, c_id);
    auto it = index.find(static_cast<int>(id));
    if (it == index.end())
      throw InputError(path, row.line,
                       "unknown id " + std::to_string(id) + ": not in the layout " + layout.origin);
    if (id != previous_id) {
      if (done[it->second] || id < previous_id)
        throw InputError(
            path, row.line,
            "rows must be sorted by id then t: id " + std::to_string(id) + " out of order");
      if (previous_id >= 0) done[index[static_cast<int>(previous_id)]] = true;
      previous_id = id;
    }
    const Sample s{t.number(row, c_t), t.number(row, c_a) * kRadPerDeg,
                   t.number(row, c_b) * kRadPerDeg, row.line};
    auto& list = rows[it->second];
    if (!list.empty() && !(s.t > list.back().t))
      throw InputError(path, row.line, "column 't_s': times must increase for each id");
    list.push_back(s);
  }
  Trajectory tr;
  tr.positioners = layout.positioners.size();
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].empty())
      throw InputError(
          path, 0,
          "positioner " + std::to_string(layout.positioners[i].id) + " of the layout has no rows");
    if (i == 0) {
      for (const Sample& s : rows[i]) tr.times.push_back(s.t);
      if (tr.times.front() != 0)
        throw InputError(path, rows[i].front().line,
                         "column 't_s': the first sample must be at t = 0");
    } else if (rows[i].size() != tr.times.size()) {
      throw InputError(path, rows[i].back().line,
                       "positioner " + std::to_string(layout.positioners[i].id) + " has " +
                           std::to_string(rows[i].size()) + " samples, expected " +
                           std::to_string(tr.times.size()) +
                           " (all positioners share the same sample times)");
    }
    for (size_t k = 0; k < rows[i].size(); ++k)
      if (std::abs(rows[i][k].t - tr.times[k]) > 1e-9)
        throw InputError(path, rows[i][k].line,
                         "column 't_s': sample times differ from those of the first positioner");
  }
  tr.alpha.resize(tr.samples() * tr.positioners);
  tr.beta.resize(tr.alpha.size());
  for (size_t i = 0; i < rows.size(); ++i)
    for (size_t k = 0; k < rows[i].size(); ++k) {
      tr.alpha[k * tr.positioners + i] = rows[i][k].a;
      tr.beta[k * tr.positioners + i] = rows[i][k].b;
    }
  return tr;
}

}  // namespace fibertwin
