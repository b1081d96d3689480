#include "planner/move_table_export.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <map>
#include <set>

#include "models/drive.h"
#include "models/error.h"
#include "models/model.h"
#include "planner/check.h"

namespace fibertwin {

namespace {

// Plan samples per row at first: 0.4 s at the plan's 0.05 s, 20 rows for a DESI move of 8 s,
// within the firmware's 50 with room for the rows that refining adds.
constexpr long kFirstStride = 8;

// How one positioner's rows are made: at which plan samples a row begins, after which of them
// a turn too short to cruise creeps instead of waiting, and whether it ends with antibacklash.
struct Recipe {
  std::set<long> keys;
  std::set<long> eager;
  bool backlash = true;
  bool refined = false;
};

// One positioner's rows as built, each with the plan samples it spans (-1 for the automatic
// rows after the plan's) and, once the clock is set, when it starts.
struct Built {
  std::vector<MoveTable::Row> rows;
  std::vector<long> from, to;
  std::vector<double> start_s;
};

bool holds(const MoveTable::Row& r) {
  return r.axis[0].steps == 0 && r.axis[1].steps == 0;
}

// The axis for a turn from `q` as axis_for makes it, its end kept within [lo, hi]: the turn is
// cut to the range, and a step that rounding puts past it is given back.
MoveTable::Axis turn(const DriveRules& rules, double q, double want, bool allow_cruise, double lo,
                     double hi) {
  want = std::clamp(q + want, lo, hi) - q;
  MoveTable::Axis a = axis_for(rules, want, allow_cruise);
  const auto outside = [&] {
    const double end = q + axis_motion(rules, a).distance;
    return end > hi || end < lo;
  };
  while (a.steps != 0 && outside()) a.steps += a.steps > 0 ? -1 : 1;
  // Given back below what cruises: the same turn in creep steps.
  if (a.cruise && std::abs(a.steps) * rules.cruise_step <= rules.min_cruise) {
    a = axis_for(rules, want, false);
    while (a.steps != 0 && outside()) a.steps += a.steps > 0 ? -1 : 1;
  }
  return a;
}

Built build(const Scene& scene, const Trajectory& plan, size_t i, const Recipe& recipe) {
  const DriveRules& rules = *scene.model.drive;
  const Arm& arm = scene.arms[i];
  const double lo[2] = {arm.alpha.min, arm.beta.min}, hi[2] = {arm.alpha.max, arm.beta.max};
  const long last = static_cast<long>(plan.samples()) - 1;
  const auto at = [&](long k, int joint) {
    const JointPose p = plan.pose(static_cast<size_t>(k), i);
    return joint == 0 ? p.alpha : p.beta;
  };
  double q[2] = {at(0, 0), at(0, 1)};
  Built b;
  const auto push = [&](const MoveTable::Row& row, long from, long to) {
    for (int joint = 0; joint < 2; ++joint)
      q[joint] += axis_motion(rules, row.axis[joint]).distance;
    b.rows.push_back(row);
    b.from.push_back(from);
    b.to.push_back(to);
  };
  // DESI's software backs each joint that moved off against its final approach after the rows
  // and creeps it back to the goal (posmovetable's _calculate_true_moves), so that the gears'
  // play is always taken up from one side. The last row can instead turn the joint straight to
  // where that backup would end, at cruise where the turn is long enough, and the final creep
  // come back from there: the same approach, a creep row fewer. That is quicker unless it makes a
  // turn that would have cruised too short to (a joint coming down onto a goal it backs off
  // above): each unit takes the quicker of the two.
  double backup[2] = {0, 0};
  for (int joint = 0; joint < 2 && rules.backlash > 0 && recipe.backlash; ++joint)
    for (long k = 1; k <= last; ++k)
      if (std::abs(at(k, joint) - at(0, joint)) > rules.creep_step / 2) {
        backup[joint] = -rules.backlash_dir[joint] * rules.backlash;
        break;
      }
  const bool backs = backup[0] != 0 || backup[1] != 0;
  // The row from `from` to `to`, each joint turned by `extra` past where the plan has it then;
  // `made[joint]`: its turn is made even too short to cruise (it creeps).
  const auto row_to = [&](const double from_q[2], long to, const double extra[2],
                          const bool made[2]) {
    MoveTable::Row row;
    for (int joint = 0; joint < 2; ++joint) {
      const double want = at(to, joint) + extra[joint] - from_q[joint];
      // A turn too short to cruise would creep at 1.5 % of cruise speed, holding every unit's
      // next row back: it waits, and the next row takes it with its own.
      if (made[joint] || std::abs(want) > 2 * rules.ramp + rules.min_cruise)
        row.axis[joint] = turn(rules, from_q[joint], want, true, lo[joint], hi[joint]);
    }
    return row;
  };
  const auto after = [&](const double from_q[2], const MoveTable::Row& row, double out[2]) {
    for (int joint = 0; joint < 2; ++joint)
      out[joint] = from_q[joint] + axis_motion(rules, row.axis[joint]).distance;
  };
  const double none[2] = {0, 0};
  for (auto it = recipe.keys.begin(); std::next(it) != recipe.keys.end(); ++it) {
    const long from = *it, to = *std::next(it);
    const bool eager = recipe.eager.count(from);
    if (to != last) {
      const bool made[2] = {eager, eager};
      push(row_to(q, to, none, made), from, to);
      continue;
    }
    // The last row, and the rows after it: what it leaves, the final creep takes.
    std::vector<MoveTable::Row> tail[2];
    for (int way = 0; way < 2; ++way) {
      const bool folded = way == 0;
      bool made[2];
      for (int joint = 0; joint < 2; ++joint)
        made[joint] = eager || !rules.final_creep || (folded && backup[joint] != 0);
      double x[2];
      tail[way].push_back(row_to(q, to, folded ? backup : none, made));
      after(q, tail[way].back(), x);
      if (!folded && backs) {
        MoveTable::Row back;
        for (int joint = 0; joint < 2; ++joint)
          if (backup[joint] != 0)
            back.axis[joint] = turn(rules, x[joint], backup[joint], true, lo[joint], hi[joint]);
        tail[way].push_back(back);
        after(x, back, x);
      }
      if (rules.final_creep || backs) {
        MoveTable::Row creep;
        for (int joint = 0; joint < 2; ++joint)
          creep.axis[joint] =
              turn(rules, x[joint], at(last, joint) - x[joint], false, lo[joint], hi[joint]);
        tail[way].push_back(creep);
      }
      if (!backs) break;  // without a backup the two ways are one
    }
    const auto took = [&](const std::vector<MoveTable::Row>& rows) {
      double t = 0;
      for (const MoveTable::Row& r : rows) t += row_move_time(rules, r);
      return t;
    };
    const std::vector<MoveTable::Row>& best =
        backs && took(tail[1]) < took(tail[0]) ? tail[1] : tail[0];
    push(best[0], from, to);
    for (size_t r = 1; r < best.size(); ++r)
      if (!holds(best[r])) push(best[r], -1, -1);
  }
  return b;
}

// The clock: a row of the plan's samples k..k' ends no earlier than their time apart after the
// row before it, nor before the slowest unit's row ending at k' has made its move; each unit
// then pauses (in whole ms) until that time. The rows ending at the plan's last sample, and the
// automatic rows after them, follow without pauses.
void set_clock(const DriveRules& rules, const Trajectory& plan, std::vector<Built>& built) {
  const size_t m = plan.samples();
  std::vector<std::vector<std::pair<size_t, size_t>>> ending(m);
  for (size_t i = 0; i < built.size(); ++i) {
    built[i].start_s.assign(built[i].rows.size(), 0);
    for (size_t r = 0; r < built[i].rows.size(); ++r)
      if (built[i].to[r] >= 0) ending[static_cast<size_t>(built[i].to[r])].push_back({i, r});
  }
  std::vector<double> s(built.size(), 0);
  double clock = 0;
  for (size_t k = 1; k < m; ++k) {
    clock += plan.times[k] - plan.times[k - 1];
    for (auto [i, r] : ending[k])
      clock = std::max(clock, s[i] + row_move_time(rules, built[i].rows[r]));
    for (auto [i, r] : ending[k]) {
      MoveTable::Row& row = built[i].rows[r];
      const double move = row_move_time(rules, row);
      built[i].start_s[r] = s[i];
      // After the plan's last row nothing is left to keep in step with: the final creep follows
      // at once.
      row.pause_ms =
          k + 1 == m ? 0
                     : std::max(0, static_cast<int>(std::ceil((clock - s[i] - move) * 1e3 - 1e-6)));
      s[i] += move + 1e-3 * row.pause_ms;
    }
  }
  for (size_t i = 0; i < built.size(); ++i)
    for (size_t r = 0; r < built[i].rows.size(); ++r)
      if (built[i].to[r] < 0) {
        built[i].start_s[r] = s[i];
        s[i] += row_move_time(rules, built[i].rows[r]);
      }
}

// The rows a driver takes: a row that holds both joints becomes pause (of the row before it, or
// a leading row of no steps, as DESI's hardware tables carry a prepause), within the longest
// pause; nothing after the last move.
std::vector<MoveTable::Row> driver_rows(const DriveRules& rules, const Built& b) {
  std::vector<MoveTable::Row> out;
  for (const MoveTable::Row& row : b.rows) {
    if (!holds(row)) {
      out.push_back(row);
      continue;
    }
    int pause = row.pause_ms;
    while (pause > 0) {
      if (out.empty() || out.back().pause_ms == rules.max_pause_ms) out.emplace_back();
      const int take = std::min(pause, rules.max_pause_ms - out.back().pause_ms);
      out.back().pause_ms += take;
      pause -= take;
    }
  }
  while (!out.empty() && holds(out.back())) out.pop_back();
  if (!out.empty()) out.back().pause_ms = 0;
  return out;
}

// Changes the recipe of a unit where its replay touched at `t`: the row then halved, else its
// short turns crept; in the last rows (the plan's last, the final creep), else no antibacklash;
// where that row has nothing left, the one before it, which brought the unit there (with the
// turns it left for later). False when no row up to t has anything left.
bool refine(const Built& b, Recipe& recipe, long last, double t) {
  if (b.rows.empty()) return false;
  const auto after = std::upper_bound(b.start_s.begin(), b.start_s.end(), t);
  size_t r = after == b.start_s.begin() ? 0 : static_cast<size_t>(after - b.start_s.begin()) - 1;
  for (;; --r) {
    const bool planned = b.from[r] >= 0;
    if (planned && b.to[r] - b.from[r] >= 2) {
      recipe.refined = true;
      return recipe.keys.insert((b.from[r] + b.to[r]) / 2).second;
    }
    if (planned && recipe.eager.insert(b.from[r]).second) {
      recipe.refined = true;
      return true;
    }
    if ((!planned || b.to[r] == last) && recipe.backlash) {
      recipe.backlash = false;
      return true;
    }
    if (r == 0) return false;
  }
}

// Between two samples of the replay a joint strays from the chord that check sweeps by at most
// a dt^2 / 8 where it ramps (a the ramps' acceleration: its speed is continuous, even where a
// row starts or ends), or creep dt / 4 where a creep starts or stops. A body then strays by at
// most that times its lever from each joint; the replay is checked with every envelope layer
// that much wider, so that clear in check is clear for the firmware's motion between samples.
double replay_margin_mm(const Scene& scene) {
  const DriveRules& r = *scene.model.drive;
  const double dt = kMoveTableSampleS;
  const double cruise = r.ramp > 0 ? r.cruise_speed * r.cruise_speed / (2 * r.ramp) * dt * dt / 8
                                   : r.cruise_speed * dt / 4;
  const double stray = std::max(cruise, r.creep_speed * dt / 4);
  double beta_lever = 0, alpha_arm = 0;
  for (const EnvelopeLayer& l : scene.model.layers)
    beta_lever = std::max(beta_lever, std::max(std::abs(l.s0_mm), std::abs(l.s1_mm)) + l.radius_mm);
  for (const Arm& a : scene.arms) alpha_arm = std::max(alpha_arm, a.l1);
  return stray * (alpha_arm + 2 * beta_lever);
}

}  // namespace

MoveTableExport export_move_table(const Scene& scene, const Trajectory& plan, int threads,
                                  const std::string& origin) {
  FIBERTWIN_DEMAND(scene.model.drive && scene.model.drive->kind == DriveRules::Kind::kMoveTable,
                   "export_move_table: the model has no move-table rule set");
  const DriveRules& rules = *scene.model.drive;
  require_passes_check(scene, plan, threads, origin);
  const size_t n = scene.layout.positioners.size();
  std::map<int, size_t> index;
  for (size_t i = 0; i < n; ++i) index[scene.layout.positioners[i].id] = i;
  const long last = static_cast<long>(plan.samples()) - 1;
  const std::vector<long> starts = move_starts(plan), ends = move_ends(plan);
  std::vector<Recipe> recipe(n);
  for (size_t i = 0; i < n; ++i) {
    recipe[i].keys = {0, last};
    if (starts[i] == LONG_MAX) continue;
    // On one grid for all: each row's end can hold the clock back, and rows that end apart
    // would each add theirs.
    for (long k = starts[i] / kFirstStride * kFirstStride; k < ends[i]; k += kFirstStride)
      recipe[i].keys.insert(k);
  }
  Scene strict = scene;
  const double margin = replay_margin_mm(scene);
  for (EnvelopeLayer& l : strict.model.layers) l.radius_mm += margin;
  MoveTableExport out;
  out.margin_mm = margin;
  for (;;) {
    ++out.rounds;
    std::vector<Built> built(n);
    for (size_t i = 0; i < n; ++i)
      if (!scene.layout.positioners[i].obstacle_radius) built[i] = build(scene, plan, i, recipe[i]);
    set_clock(rules, plan, built);
    out.table = MoveTable{rules.name, scene.model.name, {}};
    for (size_t i = 0; i < n; ++i) {
      if (scene.layout.positioners[i].obstacle_radius) continue;
      out.table.units.push_back(
          {scene.layout.positioners[i].id, plan.pose(0, i), driver_rows(rules, built[i]), {}});
    }
    const Trajectory replay = move_table_trajectory(out.table, scene, origin);
    const CheckResult c = check_trajectory(strict, replay, threads);
    std::vector<std::pair<int, double>> touched;  // (id, t)
    for (const CheckResult::Collision& x : c.collisions) {
      touched.push_back({x.id_a, x.t_s});
      touched.push_back({x.id_b, x.t_s});
    }
    for (const CheckResult::Violation& x : c.violations) touched.push_back({x.id, x.t_s});
    if (touched.empty()) {
      out.makespan_s = replay.times.back();
      out.min_clearance_mm =
          *std::min_element(c.min_clearance_mm.begin(), c.min_clearance_mm.end()) + 2 * margin;
      break;
    }
    bool changed = false;
    for (auto [id, t] : touched) {
      const size_t i = index.at(id);
      if (!scene.layout.positioners[i].obstacle_radius)
        changed |= refine(built[i], recipe[i], last, t);
    }
    if (!changed)
      throw InputError(origin, 0,
                       "no move table of " + rules.name + " follows the plan clear of collision (" +
                           first_problem(c) +
                           " with rows of one plan sample, short turns crept and no "
                           "antibacklash); nothing written",
                       ExitCode::kCollision);
  }
  for (size_t i = 0; i < n; ++i) {
    out.refined += recipe[i].refined;
    if (!recipe[i].backlash) out.backlash_skipped.push_back(scene.layout.positioners[i].id);
  }
  for (const MoveTable::Unit& u : out.table.units) {
    out.rows += u.rows.size();
    out.max_rows = std::max(out.max_rows, u.rows.size());
  }
  const std::vector<WaveformViolation> v = move_table_violations(scene, out.table);
  for (const WaveformViolation& x : v)
    if (x.rule != "max rows")
      throw InternalError("export: a move table built here breaks its rules: " + x.message());
  if (!v.empty())
    throw InputError(origin, 0,
                     "positioner " + std::to_string(v[0].id) + " needs " +
                         std::to_string(static_cast<long>(v[0].value)) + " rows, more than the " +
                         std::to_string(rules.max_rows) + " of " + rules.name +
                         " (a plan with fewer turns, or firmware that holds more); nothing written",
                     ExitCode::kCollision);
  return out;
}

}  // namespace fibertwin
