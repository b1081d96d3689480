// plan(): the legs of a move joined into one trajectory. With the reverse strategy (the
// default) the move is planned from the targets back to the start and played backwards; the
// positioners that way could not bring home then go forward from where the reversed leg leaves
// them, with every other positioner on target and making way (design.md §4, docs/method.md).
#include <algorithm>
#include <chrono>
#include <cmath>

#include "models/error.h"
#include "planner/internal/compact.h"
#include "planner/internal/descent.h"
#include "planner/internal/finish.h"
#include "planner/internal/greedy.h"
#include "planner/internal/guard.h"
#include "planner/internal/overlap.h"
#include "planner/internal/reverse.h"
#include "planner/parallel.h"
#include "planner/planner.h"

namespace fibertwin {

namespace {

// `tail` appended to `head`; tail's first sample is head's last.
void append(Trajectory& head, const Trajectory& tail, double dt) {
  if (head.samples() == 0) {
    head = tail;
    return;
  }
  const size_t n = head.positioners;
  const long first = std::lround(head.times.back() / dt);
  for (size_t k = 1; k < tail.samples(); ++k) {
    head.times.push_back(static_cast<double>(first + static_cast<long>(k)) * dt);
    head.alpha.insert(head.alpha.end(), tail.alpha.begin() + k * n,
                      tail.alpha.begin() + (k + 1) * n);
    head.beta.insert(head.beta.end(), tail.beta.begin() + k * n, tail.beta.begin() + (k + 1) * n);
  }
}

// Played backwards on the planner's grid: every leg's sample k is at k·dt exactly, which the
// difference of two times need not give (the legs are joined by their sample counts).
Trajectory backwards_on_grid(const Trajectory& t, double dt) {
  Trajectory out = played_backwards(t);
  for (size_t k = 0; k < out.samples(); ++k) out.times[k] = static_cast<double>(k) * dt;
  return out;
}

std::vector<JointPose> last_poses(const Trajectory& t) {
  std::vector<JointPose> out(t.positioners);
  for (size_t i = 0; i < t.positioners; ++i) out[i] = t.pose(t.samples() - 1, i);
  return out;
}

void absorb(PlanResult& r, const Descent& d) {
  r.guard_holds += d.guard_cuts;
  r.escapes += d.escapes;
  r.yields += d.yields;
  for (size_t l = 0; l < d.min_clearance_mm.size(); ++l)
    r.min_clearance_mm[l] = std::min(r.min_clearance_mm[l], d.min_clearance_mm[l]);
}

// How many positioners the descent leaves away from `goal`.
size_t left_short(const Descent& d, const std::vector<JointPose>& goal) {
  const std::vector<JointPose> end = last_poses(d.trajectory);
  size_t count = 0;
  for (size_t i = 0; i < end.size(); ++i) count += end[i] != goal[i];
  return count;
}

// Ways back planned at most: each later one leaves out, or promotes, those the last left short.
// Past it the forward plan takes every positioner: with MOONS's curve guarded (--guard-bodies)
// the default field's way back needed 9 rounds, and at 8 it lost 13 targets; no full MOONS
// field of the hundred of docs/performance.md needs more than 8.
constexpr int kMaxRounds = 16;

// The forward plan is tried beside the way back only where the way back leaves at least this
// share of its targets short (see plan()).
constexpr double kForwardFallbackShare = 0.10;
// A move compacted before its finishing searches and longer than this many lower bounds (the
// makespan issue 10 asks for) is also finished first and compacted after, the shorter kept.
constexpr double kRetryAbove = 1.5;

// How many positioners of `x` ended with outcome `o`.
long outcomes(const PlanResult& x, Outcome o) {
  return std::count(x.outcome.begin(), x.outcome.end(), o);
}

// The reverse strategy. Round 1 sends every positioner to its target and plans the way back
// (leg B). Those it cannot bring home go ahead instead (leg A): forward, while every other
// positioner waits at its start; the next round plans the way back of the rest with them frozen
// where leg A left them, and the two legs are joined with B started as early as is safe. After
// `reverse_rounds` rounds, a positioner the way back leaves short waits at its start for the
// forward leg C (plan()).
Trajectory way_back(const Problem& p, const std::vector<JointPose>& start, long max_steps,
                    std::vector<JointPose>& goal, PlanResult& r) {
  const size_t n = p.size();
  const double dt = p.params.dt_s;
  std::vector<uint8_t> sent(n, 0), ahead(n, 0), frozen(n, 0);
  for (size_t i = 0; i < n; ++i) sent[i] = p.kind[i] == GoalKind::kTarget;
  std::vector<JointPose> after_a = start, from(n);
  Trajectory leg_a;
  // A positioner whose target pose crowds a neighbour where leg A leaves it waits for leg C.
  auto settle = [&] {
    for (bool settled = false; !settled;) {
      for (size_t i = 0; i < n; ++i) from[i] = sent[i] ? goal[i] : after_a[i];
      settled = true;
      for (int k : close_pairs(p, from, p.params.guard_clearance_mm))
        for (int i : {p.pairs[k].first, p.pairs[k].second})
          if (sent[i]) sent[i] = 0, settled = false;
    }
  };
  const double cap = std::max(p.params.reverse_time_factor * p.lower_bound_s,
                              p.lower_bound_s + p.params.stall_time_s);
  const long back_steps = std::min(max_steps, static_cast<long>(std::ceil(cap / dt)));
  Descent back;
  // A positioner the way back leaves short is first promoted (the highest priority, the smallest
  // zone) for the next round, and only left out if it fails again.
  Problem ranked = p;
  std::vector<uint8_t> promoted(n, 0);
  // Or, where the target leaves the parity open, tried with the other parity (if its final pose
  // clears the neighbours' final poses).
  auto other_parity = [&](size_t i) -> std::optional<JointPose> {
    const Scene& s = *p.scene;
    // A unit parked clear of a neighbour's goal has no target, and no other parity to try.
    if (s.target_of[i] < 0) return std::nullopt;
    const Target& t = s.targets.targets[s.target_of[i]];
    if (t.parity || !p.params.parity_retry) return std::nullopt;
    const Parity now = std::sin(goal[i].beta) >= 0 ? Parity::kR : Parity::kL;
    const auto alt = inverse_kinematics(
        s.arms[i], t.position, now == Parity::kR ? Parity::kL : Parity::kR, start[i].alpha);
    if (!alt) return std::nullopt;
    const JointPose q{quantize_angle(alt->alpha), quantize_angle(alt->beta)};
    for (int k : p.pairs_of[i]) {
      const size_t j = p.other(k, i);
      if (pose_clearance(s, i, q, j, sent[j] ? goal[j] : after_a[j]) < p.params.guard_clearance_mm)
        return std::nullopt;
    }
    return q;
  };
  bool greedy_on = p.params.reverse_greedy;
  for (bool home = false; !home;) {
    settle();
    const auto q = reversed_problem(ranked, from, after_a, frozen);
    back = descend(q->problem, from, back_steps);
    if (greedy_on && !back.all_home) {
      // Kaiju's stepping frees other deadlocks than the DNF's: kept where it leaves fewer short
      // (a tie keeps the DNF's, whose stragglers the searches bring home in shorter moves).
      // Where it loses the first round it is not tried again: then the field suits the DNF
      // (every full MOONS field; a fifth of the plan time for nothing).
      Descent greedy = descend_greedy(q->problem, from, back_steps);
      const bool fewer = left_short(greedy, after_a) < left_short(back, after_a);
      if (fewer) back = std::move(greedy);
      greedy_on = fewer || r.reverse_rounds > 0;
    }
    ++r.reverse_rounds;
    const std::vector<JointPose> end = last_poses(back.trajectory);
    // Leg 0: a positioner the way back left short with its beta home (folded, only its alpha
    // off) starts there instead: leg 0 turns it there first, every other one waiting at its
    // start, if that fits in the time. One left short further out goes to the next round.
    std::vector<uint8_t> off(n, 0), turned(n, 0);
    bool any_off = false, any_out = false;
    for (size_t i = 0; i < n; ++i) {
      off[i] = end[i] != after_a[i];
      turned[i] = off[i] && end[i].beta == after_a[i].beta;
      any_off |= off[i] != 0;
      any_out |= off[i] && !turned[i];
    }
    if (any_off && !any_out && leg_a.samples() == 0 && p.params.approach) {
      const long budget = max_steps - static_cast<long>(back.trajectory.samples() - 1);
      if (budget > 0) {
        const Descent zero = descend(approach_problem(p, off, end), start, budget);
        const std::vector<JointPose> there = last_poses(zero.trajectory);
        bool all = true;
        for (size_t i = 0; i < n && all; ++i) all = there[i] == end[i];
        if (all) {
          absorb(r, zero);
          absorb(r, back);
          for (size_t i = 0; i < n; ++i) r.approached += off[i];
          for (size_t i = 0; i < n; ++i)
            r.reverse_dropped += p.kind[i] == GoalKind::kTarget && !sent[i];
          Trajectory t = zero.trajectory;
          append(t, backwards_on_grid(back.trajectory, dt), dt);
          return t;
        }
      }
    }
    std::vector<uint8_t> failed(n, 0);
    home = !any_off;
    if (!home && r.reverse_rounds >= kMaxRounds) {
      // Out of rounds (a start far from folded can fail one positioner at a time): the way back
      // sends nobody more, and the forward legs take the move.
      for (size_t i = 0; i < n; ++i) sent[i] = 0, frozen[i] = 0;
      continue;
    }
    bool promote = false;
    if (any_out)
      for (size_t i = 0; i < n; ++i)
        if (off[i] && sent[i] && promoted[i] < p.params.promotions &&
            !(turned[i] && p.params.approach)) {
          ++promoted[i], promote = true;
          if (const auto alt = other_parity(i)) {
            goal[i] = *alt;
            ranked.goal[i] = *alt;
            ++r.parity_retries;
          }
          ranked.rank[i] -= static_cast<int>(n);
          ranked.avoid[i] = p.params.avoid_min;
        }
    if (promote) {
      home = false;
      continue;
    }
    for (size_t i = 0; i < n; ++i) {
      // With some further out, those only turned wait for leg 0 of the next round.
      if (!off[i] || (any_out && turned[i] && p.params.approach)) continue;
      if (sent[i])
        sent[i] = 0, failed[i] = 1;
      else
        frozen[i] = 1;  // pushed aside and not back: an obstacle in the next round
    }
    if (home || r.reverse_rounds >= p.params.reverse_rounds) continue;
    for (size_t i = 0; i < n; ++i) ahead[i] |= failed[i];
    const Descent a = descend(restricted_problem(p, ahead), start, back_steps);
    absorb(r, a);
    leg_a = a.trajectory;
    after_a = last_poses(leg_a);
  }
  absorb(r, back);
  for (size_t i = 0; i < n; ++i) r.reverse_dropped += p.kind[i] == GoalKind::kTarget && !sent[i];
  const Trajectory leg_b = backwards_on_grid(back.trajectory, dt);
  if (leg_a.samples() == 0) return leg_b;
  // Those of leg A may have made way in leg B: then B can only follow A.
  bool still = true;
  for (size_t k = 1; k < leg_b.samples() && still; ++k)
    for (size_t i = 0; i < n && still; ++i) still = !ahead[i] || leg_b.pose(k, i) == after_a[i];
  if (!still) {
    Trajectory t = leg_a;
    append(t, leg_b, dt);
    return t;
  }
  return overlap(p, leg_a, ahead, leg_b, dt,
                 std::max(1L, std::lround(p.params.overlap_step_s / dt)));
}

// The smallest clearance per layer over every sample of `t`, into `least`.
void min_clearances(const Problem& p, const Trajectory& t, std::vector<double>& least) {
  const size_t n = p.size(), layers = p.scene->model.layers.size();
  std::vector<double> c;
  std::vector<uint8_t> far;
  std::vector<int> updated;
  std::vector<JointPose> q(n), before(n);
  least.assign(layers, 1e300);
  // As the descents count it: pairs far apart kept as a bound, measured where it could be the
  // least; only the pairs measured again at each sample looked at.
  const auto count = [&](size_t x) { count_least(p, q, c, far, x, least); };
  for (size_t k = 0; k < t.samples(); ++k) {
    for (size_t i = 0; i < n; ++i) q[i] = t.pose(k, i);
    if (k == 0) {
      pair_clearances(p, q, c);
      far.assign(c.size(), 0);
      for (size_t x = 0; x < c.size(); ++x) count(x);
    } else {
      update_clearances(p, before, q, c, &far, &updated);
      for (int pair : updated)
        for (size_t l = 0; l < layers; ++l) count(static_cast<size_t>(pair) * layers + l);
    }
    std::swap(q, before);
  }
}

// The finishing stage for those the descents leave short. What the descents did after the last
// arrival of a positioner that stays arrived (the stragglers creeping until the cap) is dropped,
// and the searches take over from there, within the move's cap. Kept only if it brings more
// fibers onto their targets (or as many, sooner).
void finish_stragglers(const Problem& p, const std::vector<JointPose>& goal, long max_steps,
                       PlanResult& r) {
  const Scene& s = *p.scene;
  const size_t n = p.size();
  Trajectory& t = r.trajectory;
  const size_t m = t.samples();
  if (m == 0) return;
  std::vector<uint8_t> stays(n, 0);
  bool any_short = false;
  for (size_t i = 0; i < n; ++i) {
    stays[i] = t.pose(m - 1, i) == goal[i];
    any_short |= p.kind[i] == GoalKind::kTarget && !stays[i];
  }
  if (!any_short) return;
  size_t last = 0;  // the last sample at which one that stays arrived was not yet there
  for (size_t k = m; k-- > 0 && last == 0;)
    for (size_t i = 0; i < n; ++i)
      if (stays[i] && t.pose(k, i) != goal[i]) {
        last = k + 1;
        break;
      }
  auto on_target = [&](const Trajectory& x) { return fibers_on_target(s, x, x.samples() - 1); };
  Trajectory cut = t;
  cut.keep_samples(last + 1);
  const Finish f = finish(p, goal, cut, max_steps);
  const int before = on_target(t), after = on_target(cut);
  if (after < before || (after == before && cut.samples() >= m)) return;
  t = std::move(cut);
  r.steps = static_cast<int>(t.samples() - 1);
  // The clearance of the move as it now is (what was cut no longer counts): measured once, at the
  // end of plan(), on the move kept.
  r.min_clearance_mm.clear();
  r.finished = f.brought;
  r.stepped_aside = f.stepped;
  r.folded_aside = f.folded;
  r.walled_in = f.walled_in;
  bool home = true;
  for (size_t i = 0; i < n; ++i)
    home = home && (!p.movable(i) || t.pose(t.samples() - 1, i) == goal[i]);
  if (home) r.stop_reason = "converged";
}

}  // namespace

PlanResult plan(const Problem& p, const ProgressFn& progress) {
  const auto clock_start = std::chrono::steady_clock::now();
  const Scene& s = *p.scene;
  const size_t n = p.size(), layers = s.model.layers.size();
  const double dt = p.params.dt_s;
  FIBERTWIN_DEMAND(dt > 0 && std::isfinite(dt), "planner: dt must be positive");
  const long max_steps = max_move_steps(p);

  PlanResult r;
  r.strategy_used = p.params.reverse ? "reverse" : "forward";
  r.min_clearance_mm.assign(layers, 1e300);
  std::vector<JointPose> start(n);
  for (size_t i = 0; i < n; ++i)
    start[i] = {quantize_angle(s.start[i].alpha), quantize_angle(s.start[i].beta)};

  std::vector<JointPose> from = start;
  long budget = max_steps;
  std::vector<JointPose> goal = p.goal;
  if (p.params.reverse) {
    r.trajectory = way_back(p, start, max_steps, goal, r);
    r.steps = static_cast<int>(r.trajectory.samples() - 1);
    from = last_poses(r.trajectory);
    budget = std::max(0L, max_steps - r.steps);
  }
  bool all_home = true;
  for (size_t i = 0; i < n; ++i) all_home = all_home && (!p.movable(i) || from[i] == goal[i]);
  r.stop_reason = "converged";
  if (!all_home && budget > 0) {
    // The forward descent, from the start or from where the reversed leg leaves off.
    Problem c = with_goals(p, goal);
    if (p.params.reverse) c.params.max_yields = p.params.reverse_yields;
    const Descent fwd = descend(c, from, budget, progress);
    absorb(r, fwd);
    append(r.trajectory, fwd.trajectory, dt);
    r.steps += static_cast<int>(fwd.steps);
    r.stop_reason = fwd.stop_reason;
  } else if (!all_home) {
    r.stop_reason = "time limit";
  }
  if (r.trajectory.samples() == 0) {
    r.trajectory.positioners = n;
    r.trajectory.times.push_back(0);
    for (size_t i = 0; i < n; ++i) {
      r.trajectory.alpha.push_back(start[i].alpha);
      r.trajectory.beta.push_back(start[i].beta);
    }
  }
  if (progress && p.params.reverse && all_home) {
    int targets = 0, converged = 0;
    for (size_t i = 0; i < n; ++i) {
      targets += s.target_of[i] >= 0;
      converged += fiber_on_target(s, i, from[i]);
    }
    progress(r.trajectory.times.back(), converged, targets);
  }

  // What the report derives from the trajectory.
  auto conclude = [&](PlanResult& x) {
    x.converged_count = fibers_on_target(s, x.trajectory);
    x.makespan_s = x.trajectory.times.back();
    classify_outcomes(p, last_poses(x.trajectory), x.outcome, x.final_error_mm);
    for (double& c : x.min_clearance_mm)
      if (c > 1e299) c = 0;
    x.deadlocks = diagnose_deadlocks(p, x.trajectory, x.goal);
    // The finishing searches proved more: no way past the fixed neighbours (where the target
    // pose is not simply occupied).
    for (Deadlock& d : x.deadlocks)
      if (d.kind != "target occupied" &&
          std::find(x.walled_in.begin(), x.walled_in.end(), d.index) != x.walled_in.end()) {
        d.kind = "walled in";
        d.blockers.clear();
        for (int k : p.pairs_of[d.index]) {
          const size_t j = p.other(k, d.index);
          if (!p.movable(j)) d.blockers.push_back(s.layout.positioners[j].id);
        }
      }
  };
  r.goal = goal;
  conclude(r);
  auto finish_plan = [&](PlanResult& x) {
    const long finish_steps =
        p.params.max_time_s > 0
            ? max_steps
            : std::max(max_steps, static_cast<long>(std::floor(
                                      p.params.finish_time_factor * p.lower_bound_s / dt + 1e-9)));
    finish_stragglers(p, x.goal, finish_steps, x);
    conclude(x);
  };
  bool finished = false;
  if (p.params.reverse && p.params.forward_fallback) {
    // Left someone short: the forward plan too, and the better of the two (more converged, then
    // the shorter move). The forward DNF wins where the start is not folded and crowded (paper
    // Fig. 5: a positioner that starts next to its target backs away and returns).
    // Only where the way back leaves many short: the forward DNF alone leaves 5-9 % of a full
    // MOONS field short, the way back at most 3.3 % of any MOONS field recorded or generated,
    // and 28-43 % of the recorded SDSS-V fields, where the forward plan wins (docs/performance.md,
    // "Where a plan's time goes"). Elsewhere the forward plan would cost time for nothing.
    // Or where one left short has its target held by a neighbour without a target, which
    // holds its start on the way back and may only make way forward (SDSS-V's plates: the way
    // back stepped as SDSS-V steps it leaves 2-5 % short, 12 of 456 held so on one plate).
    int sent = 0, short_of = 0;
    bool held = false;
    auto shortfall = [&] {
      sent = short_of = 0;
      held = false;
      for (size_t i = 0; i < n; ++i) {
        sent += p.targeted(i);
        if (!p.targeted(i) || r.outcome[i] == Outcome::kConverged) continue;
        ++short_of;
        for (int k : p.pairs_of[i]) {
          const size_t j = p.other(k, i);
          held =
              held || (p.kind[j] == GoalKind::kHold &&
                       pose_clearance(s, i, r.goal[i], j, start[j]) < p.params.guard_clearance_mm);
        }
      }
      return short_of > 0 && (held || short_of >= kForwardFallbackShare * sent);
    };
    bool try_forward = shortfall();
    if (try_forward && held && p.params.finish) {
      // Finished first: the searches often bring the held one home too (MOONS 2016 fields).
      finish_plan(r);
      finished = true;
      try_forward = shortfall();
    }
    if (try_forward) {
      Problem f = p;
      f.params.reverse = false;
      // Compared as planned, the shorter move winning a tie; compaction then shortens whichever
      // won (compacted first, a forward plan won ties it lost once finished: SDSS-V seed 6, 544
      // -> 542 converged). Where a target is held, both are compared finished: the way back
      // leaves fewer short than the forward plan, but the searches free more of the forward
      // plan's (SDSS-V's APO configuration: 440 against 336 as planned, 444 against 453
      // finished); a tie then keeps the way back, whose move compacts further.
      f.params.finish = finished;
      f.params.compact = false;
      PlanResult forward = plan(f);
      const long home = outcomes(r, Outcome::kConverged),
                 home_forward = outcomes(forward, Outcome::kConverged);
      if (home_forward > home ||
          (home_forward == home && !finished && forward.makespan_s < r.makespan_s)) {
        forward.reverse_rounds = r.reverse_rounds;
        forward.reverse_dropped = r.reverse_dropped;
        forward.strategy_used = "forward";
        r = std::move(forward);
      }
    }
  }
  auto compact_plan = [&](PlanResult& x) {
    if (const long saved = compact(p, x.trajectory); saved > 0) {
      x.compacted_s += static_cast<double>(saved) * dt;
      x.steps = static_cast<int>(x.trajectory.samples() - 1);
      x.min_clearance_mm.clear();  // measured at the end, as after finish_stragglers
      conclude(x);
    }
  };
  const bool to_finish = p.params.finish && !finished;
  if (!p.params.compact) {
    if (to_finish) finish_plan(r);
  } else if (!to_finish || outcomes(r, Outcome::kDeadlocked) == 0) {
    if (to_finish) finish_plan(r);
    compact_plan(r);
  } else {
    // Compacted, finished, compacted again. Finished in the way back as planned, the searches
    // bring the ones left short home beside its late starters, which compaction then cannot start
    // early; compacted first, they often place them only at the short move's end. So where that
    // move is long, or leaves someone short, it is also finished first and compacted after, and
    // the better kept (docs/performance.md, "Compaction before the finishing searches").
    PlanResult other = r;
    auto compacted_first = [&] {
      compact_plan(r);
      finish_plan(r);
      compact_plan(r);
    };
    auto finished_first = [&] {
      finish_plan(other);
      compact_plan(other);
    };
    auto both_count = [&] {
      return r.makespan_s > kRetryAbove * p.lower_bound_s || outcomes(r, Outcome::kDeadlocked) > 0;
    };
    if (p.params.threads > 1) {
      // Both at once, each on a thread of its own (their own loops then run serially); the
      // finished-first one is kept by the same rule as on one thread, so the plan is the same.
      parallel_for(2, 2, 1, [&](long k) { k == 0 ? compacted_first() : finished_first(); });
    } else {
      compacted_first();
      if (both_count()) finished_first();
    }
    if (both_count()) {
      const long home = outcomes(r, Outcome::kConverged),
                 home_other = outcomes(other, Outcome::kConverged);
      if (home_other > home || (home_other == home && other.makespan_s < r.makespan_s))
        r = std::move(other);
    }
  }
  // Emptied where the finishing searches or compaction changed the move: the least clearances of
  // the move kept, measured once (a tenth of the default field's plan, measured after each).
  if (r.min_clearance_mm.empty()) {
    min_clearances(p, r.trajectory, r.min_clearance_mm);
    for (double& c : r.min_clearance_mm)
      if (c > 1e299) c = 0;
  }
  r.plan_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return r;
}

}  // namespace fibertwin
