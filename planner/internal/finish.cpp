#include "planner/internal/finish.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "models/envelope.h"
#include "planner/internal/fold_through.h"
#include "planner/internal/guard.h"
#include "planner/internal/lattice.h"
#include "planner/internal/pair_search.h"
#include "planner/internal/timed_search.h"
#include "planner/parallel.h"

namespace fibertwin {

namespace {

// Cells one search may expand: a whole joint space of MOONS or SDSS-V at 2° is 20000-40000.
constexpr int kMaxNodes = 60000;
// States one timed search may expand.
constexpr int kMaxTimedNodes = 40000;
// States all the timed searches of one finishing stage may expand, per positioner of the field
// (O(N) however many stay short): on full MOONS fields they took 6000-225000 in all; where many
// stay short (SDSS-V), what is over is left to the lattice search.
constexpr long kTimedBudgetPerPositioner = 400;
// A search allowed fewer states than this is not started.
constexpr int kMinTimedNodes = 1000;
// Neighbours asked to step aside for one positioner (3 left SDSS-V 1027 seed 4's robot 398
// short: its path crossed 4).
constexpr size_t kMaxAsked = 4;
// Paths through the movable neighbours one positioner tries, each round those with no place
// aside (way_through's `fixed`).
constexpr size_t kMaxPaths = 3;
// Places aside a neighbour tries, each with a search back of at most kReturnNodes cells, before
// it takes the nearest one whatever its way back.
constexpr int kParkTries = 8;
constexpr int kReturnNodes = 5000;
// Pairs of cells one search of two positioners at once may expand (about 3.5 µs each on MOONS), and
// all those of one finishing stage, per positioner of the field (so the stage stays O(N)). On the
// guarded MOONS field the four it found took 22 000 to 600 000.
constexpr long kMaxPairNodes = 1000000;
// The same for one asked again, once nothing else is left to try, because its search ran out of
// its share: SDSS-V 4921 seed 1's robots 1030 and 3924 needed 3.1 and 4.5 million.
constexpr long kMaxRetryPairNodes = 4000000;
// And greedier: what a search that exhausted its share failed to find is deeper, not wider (3924
// in 2.3 million at 30, not in 4 million at 10; 1030 in 1.0 million instead of 3.1).
constexpr long kRetryPairGreed = 30;
constexpr long kPairBudgetPerPositioner = 10000;
constexpr long kMinPairNodes = 10000;
// Neighbours of both that may fold first, where two cannot pass moving together as the others
// stand.
constexpr size_t kMaxBeside = 2;
// Those left short that may try folding their neighbours out of the way (group_action), in all
// the rounds of one stage, per positioner of the field: each try is up to a few dozen searches.
constexpr long kGroupTriesPerPositioner = 8;  // per 100

// One positioner's part of an action: a path from where it stands, started at sample `at` (a
// timed path) or when schedule() decides (-1).
struct Part {
  size_t who;
  StepPath path;
  long at = -1;
  bool retime = false;  // may take a timed path instead, among the parts before it
  // Of two moving together, the one placed first names the other: their pair is checked when
  // the other's part, which follows it, is placed.
  long first_of = -1;
};
// The parts in the order they run: those who step aside, the one they make way for, and their
// returns.
struct Action {
  std::vector<Part> parts;
  int stepped = 0;  // neighbours that step aside
  int folded = 0;   // of those, the ones that fold
};

// The neighbours of `i` that can step aside: all but the disabled (one without a target, or with
// one it cannot reach, steps aside and back as one on its target does).
std::vector<uint8_t> movable_neighbours(const Problem& p, size_t i) {
  std::vector<uint8_t> soft(p.size(), 0);
  for (int k : p.pairs_of[i]) {
    const size_t j = p.other(k, i);
    soft[j] = p.movable(j);
  }
  return soft;
}

// plan_action's ways with neighbours stepping aside: its path through the `soft` ones, those it
// touches aside one after another and back, or, with one, the two together. `fixed` gets the
// first that had no place aside at all.
std::optional<Action> way_through(const Problem& p, size_t i, const std::vector<long>& moved,
                                  long pair_nodes, long pair_greed, long& pair_spent,
                                  const std::vector<JointPose>& poses,
                                  const std::vector<JointPose>& goal,
                                  const std::vector<uint8_t>& short_of,
                                  const std::vector<uint8_t>& soft, std::vector<size_t>* in_way,
                                  std::optional<size_t>& fixed) {
  const LatticeSearch through(p, i, poses, soft);
  auto mine = through.path(poses[i], goal[i], kMaxNodes);
  if (!mine) return std::nullopt;
  const std::vector<size_t> helpers = through.touched(*mine);
  if (in_way) *in_way = helpers;
  if (helpers.empty() || helpers.size() > kMaxAsked) return std::nullopt;
  // Aside one after another and back in the opposite order; `careful`: each to a place it can
  // come back from once `i` has arrived (those asked before it still aside, those after it
  // back), the nearest such of the first kParkTries clear of i's path, else to the nearest place.
  // `first_parks` is false when the first helper has no place aside at all: then neither has it
  // carefully (but the two may still pass moving together).
  bool first_parks = true;
  std::optional<size_t> stuck;  // the first that could not step aside, or not come back
  // Those of `aside` back from where they stepped aside to, last first, among `now`, their parts
  // added to `action`. One without a target of its own, or short of it anyway, may stay where it
  // stepped aside to (and is tried again from there); any other that cannot come back is returned.
  const auto come_back = [&](const std::vector<size_t>& aside, std::vector<JointPose>& now,
                             Action& action) -> std::optional<size_t> {
    for (size_t h = aside.size(); h-- > 0;) {
      const size_t j = aside[h];
      std::optional<StepPath> ret =
          way_back(LatticeSearch(p, j, now), j, now[j], poses, goal, short_of, kMaxNodes);
      if (!ret) {
        if (p.kind[j] != GoalKind::kTarget || short_of[j]) continue;
        return j;
      }
      now[j] = ret->back();
      action.parts.push_back(Part{j, std::move(*ret)});
    }
    return std::nullopt;
  };
  const auto in_turn = [&](bool careful) -> std::optional<Action> {
    Action action{{}, static_cast<int>(helpers.size())};
    std::vector<JointPose> now = poses;
    for (size_t j : helpers) {
      int tries = 0;
      const auto returns = [&](const JointPose& here) {
        if (++tries >= kParkTries) return true;
        std::vector<JointPose> then = now;
        then[j] = here;
        then[i] = goal[i];
        return way_back(LatticeSearch(p, j, then), j, here, poses, goal, short_of, kReturnNodes)
            .has_value();
      };
      auto aside = careful ? LatticeSearch(p, j, now).park(now[j], i, *mine, kMaxNodes, returns)
                           : LatticeSearch(p, j, now).park(now[j], i, *mine, kMaxNodes);
      if (!aside) {
        if (j == helpers.front()) first_parks = false;
        if (!careful && !fixed) fixed = j;
        if (!careful && !stuck) stuck = j;
        return std::nullopt;
      }
      now[j] = aside->back();
      action.parts.push_back(Part{j, std::move(*aside)});
    }
    now[i] = goal[i];
    action.parts.push_back(Part{i, *mine, -1, true});
    if (const std::optional<size_t> left = come_back(helpers, now, action)) {
      if (!careful && !stuck) stuck = left;
      return std::nullopt;
    }
    return action;
  };
  if (auto a = in_turn(false)) return a;
  if (first_parks)
    if (auto a = in_turn(true)) return a;
  // Last, i and one in its way (with no place aside clear of i's path, or none it can come back
  // from) move together: once both and their neighbours have stopped, a search in the product of
  // their joint spaces, to i's goal and the other's (or back where it was). With two or more in
  // the way, the others step aside first, one after another, and come back after.
  const std::optional<size_t> j = helpers.size() == 1 ? std::optional(helpers.front()) : stuck;
  if (!j || pair_nodes - pair_spent < kMinPairNodes) return std::nullopt;
  Action a{{}, static_cast<int>(helpers.size())};
  std::vector<JointPose> now = poses;
  std::vector<size_t> others;
  for (size_t h : helpers) {
    if (h == *j) continue;
    auto aside = LatticeSearch(p, h, now).park(now[h], i, *mine, kMaxNodes);
    if (!aside) return std::nullopt;
    now[h] = aside->back();
    a.parts.push_back(Part{h, std::move(*aside)});
    others.push_back(h);
  }
  long start = std::max(moved[i], moved[*j]);
  for (size_t x : {i, *j})
    for (int k : p.pairs_of[x]) start = std::max(start, moved[p.other(k, x)]);
  // Its own goal first if it is short of it too.
  std::vector<JointPose> ends;
  if (short_of[*j]) ends.push_back(goal[*j]);
  ends.push_back(poses[*j]);
  // The two together among `then`, after `b`'s parts; those of `aside` come back after.
  const auto together = [&](std::vector<JointPose> then, Action b,
                            const std::vector<size_t>& aside) -> std::optional<Action> {
    for (const JointPose& to : ends) {
      long used = 0;
      auto both =
          pair_path(p, i, *j, then, goal[i], to, pair_nodes - pair_spent, &used, pair_greed);
      pair_spent += used;
      if (both) {
        Part first{*j, std::move(both->second), start};
        first.first_of = static_cast<long>(i);
        b.parts.push_back(std::move(first));
        b.parts.push_back(Part{i, std::move(both->first), start});
        then[i] = goal[i];
        then[*j] = to;
        if (come_back(aside, then, b)) return std::nullopt;
        return b;
      }
      if (pair_nodes - pair_spent < kMinPairNodes) break;
    }
    return std::nullopt;
  };
  if (auto both = together(now, a, others)) return both;
  // Where the two cannot pass with everyone else still, one of the two neighbours nearest both
  // (on a hex layout, the two beside both) folds first and unfolds after (SDSS-V 1027 and 4921
  // seed 1: robot 795 and its neighbour 807 pass once 706 has folded).
  std::vector<std::pair<double, size_t>> beside;
  const Vec2 bi = p.scene->arms[i].base, bj = p.scene->arms[*j].base;
  for (int k : p.pairs_of[i]) {
    const size_t m = p.other(k, i);
    if (m == *j || !p.movable(m) || std::find(others.begin(), others.end(), m) != others.end())
      continue;
    for (int k2 : p.pairs_of[*j])
      if (p.other(k2, *j) == m) {
        const Vec2 bm = p.scene->arms[m].base;
        beside.emplace_back(std::max((bm - bi).norm(), (bm - bj).norm()), m);
      }
  }
  std::sort(beside.begin(), beside.end());
  beside.resize(std::min(beside.size(), kMaxBeside));
  for (const auto& [far, m] : beside) {
    if (pair_nodes - pair_spent < kMinPairNodes) break;
    const JointPose in{now[m].alpha, folded_beta(p.scene->arms[m])};
    if (now[m] == in) continue;
    auto fold = LatticeSearch(p, m, now).path(now[m], in, kMaxNodes);
    if (!fold) continue;
    std::vector<JointPose> then = now;
    then[m] = in;
    Action b = a;
    b.parts.push_back(Part{m, std::move(*fold)});
    ++b.stepped;
    ++b.folded;
    std::vector<size_t> aside = others;
    aside.push_back(m);
    if (auto both = together(std::move(then), std::move(b), aside)) return both;
  }
  return std::nullopt;
}

// How `i` gets to its goal with everyone else where they are: alone, or with the neighbours in
// its way stepping aside first, one after another, and returning after in the opposite order (to
// their own goals if they are short of them too, else to where they were; one without a target
// that cannot return stays aside). Where one cannot come back past `i` arrived, the same again
// with each stepping aside to a place it can come back from. `in_way` gets the neighbours its
// path through the movable ones touches, where it searched one.
std::optional<Action> plan_action(const Problem& p, size_t i, const Trajectory& tr,
                                  const std::vector<long>& moved, long max_steps, int timed_nodes,
                                  int& spent, long pair_nodes, long pair_greed, long& pair_spent,
                                  const std::vector<JointPose>& poses,
                                  const std::vector<JointPose>& goal,
                                  const std::vector<uint8_t>& short_of,
                                  std::vector<size_t>& in_way) {
  const long since = moved[i];
  // First alone, through its neighbours as they move: it may slip by before they arrive.
  if (timed_nodes >= kMinTimedNodes)
    if (auto path =
            TimedSearch(p, i, tr).path(poses[i], since, goal[i], max_steps, timed_nodes, &spent))
      return Action{{Part{i, std::move(*path), since}}, 0};
  if (auto path = LatticeSearch(p, i, poses).path(poses[i], goal[i], kMaxNodes))
    return Action{{Part{i, std::move(*path)}}, 0};
  // A neighbour with no place aside at all, however its way home goes, is as fixed as a disabled
  // one: the search goes round it instead (SDSS-V 1027 seed 5: the one path through its movable
  // neighbours crossed a folded one, which cannot fold further, and a path round it needed only
  // the other to step aside).
  std::vector<uint8_t> soft = movable_neighbours(p, i);
  for (size_t round = 0;; ++round) {
    std::optional<size_t> fixed;
    if (auto a = way_through(p, i, moved, pair_nodes, pair_greed, pair_spent, poses, goal, short_of,
                             soft, round == 0 ? &in_way : nullptr, fixed))
      return a;
    if (!fixed || round + 1 >= kMaxPaths) return std::nullopt;
    soft[*fixed] = 0;
  }
}

// Last, where neither alone, nor with a few stepping aside, nor two together find a way: those
// in i's way fold where they stand, first `in_way` (those plan_action's path through them
// touched), then all its movable neighbours.
std::optional<Action> group_action(const Problem& p, size_t i, const std::vector<size_t>& in_way,
                                   const std::vector<JointPose>& poses,
                                   const std::vector<JointPose>& goal,
                                   const std::vector<uint8_t>& short_of) {
  std::vector<std::vector<size_t>> groups;
  if (!in_way.empty()) groups.push_back(in_way);
  std::vector<size_t> near;
  for (int k : p.pairs_of[i]) near.push_back(p.other(k, i));
  std::sort(near.begin(), near.end());
  groups.push_back(near);
  for (const std::vector<size_t>& g : groups) {
    auto parts = fold_aside(p, i, g, poses, goal, short_of, kMaxNodes);
    if (!parts) continue;
    Action a{{}, 0};
    std::vector<size_t> helpers;
    for (auto& [who, path] : *parts) {
      if (who != i && std::find(helpers.begin(), helpers.end(), who) == helpers.end())
        helpers.push_back(who);
      // Only i's way home may become a timed path (not its fold, where it folds first).
      const bool home = who == i && path.back() == goal[i];
      a.parts.push_back(Part{who, std::move(path), -1, home});
    }
    a.stepped = a.folded = static_cast<int>(helpers.size());
    return a;
  }
  return std::nullopt;
}

// Samples between the candidates `rewind` tries.
constexpr long kRewindStride = 4;

// The earliest sample (of every kRewindStride-th) from which `i` could have held still to the end
// of `tr`: every move of its neighbours since is clear of it there. What a positioner left short
// did in between (creeping against a neighbour) bought nothing.
long rewind(const Problem& p, const Trajectory& tr, size_t i) {
  const Scene& s = *p.scene;
  const double threshold = p.params.guard_clearance_mm;
  const long last = static_cast<long>(tr.samples()) - 1;
  // The neighbours' frames at every sample, once.
  std::vector<size_t> near;
  for (int pk : p.pairs_of[i]) near.push_back(p.other(pk, i));
  std::vector<ArmFrame> frames(near.size() * static_cast<size_t>(last + 1));
  for (size_t q = 0; q < near.size(); ++q)
    for (long k = 0; k <= last; ++k)
      frames[q * (last + 1) + k] = arm_frame(s.arms[near[q]], tr.pose(k, near[q]));
  long best = last;
  // Held in the same pose as the candidate before, only the samples between the two are new.
  long checked_from = last;
  JointPose checked_pose = tr.pose(last, i);
  for (long cand = last - kRewindStride; cand >= 0; cand -= kRewindStride) {
    const JointPose here = tr.pose(cand, i);
    const long until = here == checked_pose ? checked_from : last;
    const ArmFrame mine = arm_frame(s.arms[i], here);
    bool ok = true;
    for (size_t q = 0; q < near.size() && ok; ++q) {
      const size_t j = near[q];
      for (long k = cand; k < until && ok; ++k) {
        const JointPose from = tr.pose(k, j), to = tr.pose(k + 1, j);
        for (const EnvelopeLayer& layer : s.model.layers) {
          const Capsule fixed = frame_capsule(mine, layer);
          const double now =
              capsule_clearance(frame_capsule(frames[q * (last + 1) + k], layer), fixed);
          if (now < threshold) {
            ok = false;
            break;
          }
          if (now - sweep_bound(s.arms[j], layer, to.alpha - from.alpha, to.beta - from.beta) >=
              threshold)
            continue;
          if (!swept_clear(Motion{&s.arms[j], from, to}, Motion{&s.arms[i], here, here}, layer,
                           threshold)) {
            ok = false;
            break;
          }
        }
      }
    }
    if (!ok) break;
    best = cand;
    checked_from = cand;
    checked_pose = here;
  }
  return best;
}

constexpr long kStartStride = 4;

// A part of an action, started at sample `start`.
struct Timed {
  const Part* part;
  long start;
  long end() const { return start + static_cast<long>(part->path.size()) - 1; }
};

// Where the parts of `plan` put `who` at sample k; before them, where `tr` has it.
JointPose pose_at(const Trajectory& tr, const std::vector<Timed>& plan, size_t who, long k) {
  const long last = static_cast<long>(tr.samples()) - 1;
  JointPose q = tr.pose(std::min(k, last), who);
  for (const Timed& t : plan)
    if (t.part->who == who && k >= t.start)
      q = t.part->path[std::min(k - t.start, static_cast<long>(t.part->path.size()) - 1)];
  return q;
}

// The frames of `tr`'s poses, per positioner, computed once as the checks of one action ask.
class FrameCache {
 public:
  FrameCache(const Scene& s, const Trajectory& tr) : s_(s), tr_(tr) {}
  const ArmFrame& frame(size_t who, long k) {
    std::vector<ArmFrame>& f = frames_[who];
    if (f.empty())
      for (size_t q = 0; q < tr_.samples(); ++q)
        f.push_back(arm_frame(s_.arms[who], tr_.pose(q, who)));
    return f[std::min(static_cast<size_t>(k), f.size() - 1)];
  }
  // The same along a part's path, which stays as it is once the part is placed.
  const ArmFrame& frame(const Part& part, size_t step) {
    std::vector<ArmFrame>& f = part_frames_[&part];
    if (f.empty())
      for (const JointPose& q : part.path) f.push_back(arm_frame(s_.arms[part.who], q));
    return f[std::min(step, f.size() - 1)];
  }

 private:
  const Scene& s_;
  const Trajectory& tr_;
  std::map<size_t, std::vector<ArmFrame>> frames_;
  std::map<const Part*, std::vector<ArmFrame>> part_frames_;
};

// The frame of `who` at sample k with `plan`'s parts (as pose_at has them: the last that has
// begun).
const ArmFrame& frame_at(const std::vector<Timed>& plan, FrameCache& cache, size_t who, long k) {
  const Timed* last = nullptr;
  for (const Timed& t : plan)
    if (t.part->who == who && k >= t.start) last = &t;
  if (last) return cache.frame(*last->part, static_cast<size_t>(k - last->start));
  return cache.frame(who, k);
}

// When `who` last moves in `tr` with `plan`'s parts.
long last_move(const std::vector<long>& moved, const std::vector<Timed>& plan, size_t who) {
  long m = moved[who];
  for (const Timed& t : plan)
    if (t.part->who == who) m = std::max(m, t.end());
  return m;
}

// Does the last part of `plan`, its positioner holding where the part ends after it, keep clear
// of every neighbour as `tr` and the parts before move them, by the guard's rule? (Each part is
// checked against everything already decided, so every pair is checked over every sample.)
bool fits(const Problem& p, const Trajectory& tr, const std::vector<Timed>& plan,
          const std::vector<long>& moved, FrameCache& cache) {
  const Scene& s = *p.scene;
  const Timed& t = plan.back();
  const size_t i = t.part->who;
  for (int pk : p.pairs_of[i]) {
    const size_t j = p.other(pk, i);
    if (t.part->first_of == static_cast<long>(j)) continue;  // checked with j's part
    // From the start of j's part if j moves together with i.
    long from = t.start;
    for (const Timed& u : plan)
      if (u.part->who == j && u.part->first_of == static_cast<long>(i))
        from = std::min(from, u.start);
    // After both have stopped, one look at the poses they keep suffices.
    const long end = std::max(t.end(), last_move(moved, plan, j));
    for (long k = from; k <= end; ++k) {
      const Motion mi{&s.arms[i], pose_at(tr, plan, i, k), pose_at(tr, plan, i, k + 1)};
      const Motion mj{&s.arms[j], pose_at(tr, plan, j, k), pose_at(tr, plan, j, k + 1)};
      if (!pair_step_clear(p, mi, frame_at(plan, cache, i, k), mj, frame_at(plan, cache, j, k)))
        return false;
    }
  }
  return true;
}

// When each part of `a` starts: the first sample (of every kStartStride-th) after its positioner
// has stopped from which it keeps clear of everything else; at the latest once its neighbours
// have stopped too, where it was planned among them as they stand. None if even that fails.
std::optional<std::vector<Timed>> schedule(const Problem& p, const Trajectory& tr, Action& a,
                                           const std::vector<long>& moved,
                                           const std::vector<JointPose>& goal, long max_steps,
                                           long& timed_left) {
  std::vector<Timed> plan;
  FrameCache cache(*p.scene, tr);
  for (size_t x = 0; x < a.parts.size(); ++x) {
    Part& part = a.parts[x];
    if (part.first_of >= 0 && x + 1 < a.parts.size()) {
      // Two moving together, planned among their neighbours as they stand: the earliest start
      // (of every kStartStride-th) after both have stopped from which both keep clear, else
      // the one planned.
      const Part& other = a.parts[x + 1];
      const auto place_both = [&](long start) {
        plan.push_back({&part, start});
        if (fits(p, tr, plan, moved, cache)) {
          plan.push_back({&other, start});
          if (fits(p, tr, plan, moved, cache)) return true;
          plan.pop_back();
        }
        plan.pop_back();
        return false;
      };
      const long earliest =
          std::max(last_move(moved, plan, part.who), last_move(moved, plan, other.who));
      // At the latest once their neighbours have stopped, those stepping aside for them too.
      long latest = part.at;
      for (size_t w : {part.who, other.who})
        for (int k : p.pairs_of[w])
          latest = std::max(latest, last_move(moved, plan, p.other(k, w)));
      bool placed = false;
      for (long start = earliest; start < latest && !placed; start += kStartStride)
        placed = place_both(start);
      if (!placed && !place_both(latest)) return std::nullopt;
      ++x;
      continue;
    }
    if (part.retime && timed_left >= kMinTimedNodes) {
      // Once those in its way have stepped aside, the quickest way among them as they move.
      long samples = static_cast<long>(tr.samples());
      for (const Timed& t : plan) samples = std::max(samples, t.end() + 1);
      const TimedSearch search(p, part.who, samples,
                               [&](size_t who, long k) { return pose_at(tr, plan, who, k); });
      const long since = last_move(moved, plan, part.who);
      // Charged to the same budget as the first searches, so the stage stays O(N).
      int spent = 0;
      const int nodes = static_cast<int>(std::min<long>(kMaxTimedNodes, timed_left));
      auto path = search.path(part.path.front(), since, goal[part.who], max_steps, nodes, &spent);
      timed_left -= spent;
      if (path) {
        part.path = std::move(*path);
        part.at = since;
      }
    }
    if (part.at >= 0) {
      plan.push_back({&part, part.at});
      if (!fits(p, tr, plan, moved, cache)) return std::nullopt;
      continue;
    }
    const size_t i = part.who;
    const long earliest = last_move(moved, plan, i);
    long latest = earliest;
    for (int k : p.pairs_of[i]) latest = std::max(latest, last_move(moved, plan, p.other(k, i)));
    bool placed = false;
    for (long start = earliest; start < latest && !placed; start += kStartStride) {
      plan.push_back({&part, start});
      placed = fits(p, tr, plan, moved, cache);
      if (!placed) plan.pop_back();
    }
    if (!placed) {
      plan.push_back({&part, latest});
      if (!fits(p, tr, plan, moved, cache)) return std::nullopt;
    }
  }
  return plan;
}

}  // namespace

Finish finish(const Problem& p, const std::vector<JointPose>& goal, Trajectory& tr,
              long max_steps) {
  Finish out;
  const size_t n = p.size();
  if (tr.samples() == 0) return out;
  auto set = [&](long k, size_t i, const JointPose& q) {
    tr.alpha[static_cast<size_t>(k) * n + i] = q.alpha;
    tr.beta[static_cast<size_t>(k) * n + i] = q.beta;
  };
  const double dt = tr.times.size() > 1 ? tr.times[1] - tr.times[0] : p.params.dt_s;
  auto extend = [&](long samples) {
    while (static_cast<long>(tr.samples()) < samples) {
      tr.times.push_back(static_cast<double>(tr.samples()) * dt);
      const size_t row = (tr.samples() - 2) * n;
      for (size_t i = 0; i < n; ++i) {
        tr.alpha.push_back(tr.alpha[row + i]);
        tr.beta.push_back(tr.beta[row + i]);
      }
    }
  };
  std::vector<JointPose> poses(n);
  auto refresh = [&] {
    for (size_t i = 0; i < n; ++i) poses[i] = tr.pose(tr.samples() - 1, i);
  };
  refresh();
  std::vector<uint8_t> short_of(n, 0), stale(n, 1), was_short(n, 0);
  auto shortfall = [&] {
    std::vector<size_t> s;
    for (size_t i = 0; i < n; ++i) {
      short_of[i] = p.kind[i] == GoalKind::kTarget && poses[i] != goal[i];
      if (short_of[i]) s.push_back(i);
    }
    // Highest priority first.
    std::sort(s.begin(), s.end(), [&](size_t a, size_t b) {
      return p.rank[a] != p.rank[b] ? p.rank[a] < p.rank[b] : a < b;
    });
    return s;
  };
  const std::vector<size_t> first_short = shortfall();
  long timed_left = kTimedBudgetPerPositioner * static_cast<long>(n);
  long pair_left = kPairBudgetPerPositioner * static_cast<long>(n);
  long group_left = kGroupTriesPerPositioner * static_cast<long>(n) / 100;
  if (first_short.empty()) return out;
  // Each one left short holds from where it stopped gaining, so its move can start early.
  std::vector<long> moved = move_ends(tr);
  for (size_t i : first_short) {
    was_short[i] = 1;
    const long from = rewind(p, tr, i);
    const JointPose q = tr.pose(from, i);
    for (long k = from + 1; k < static_cast<long>(tr.samples()); ++k) set(k, i, q);
    moved[i] = std::min(moved[i], from);
  }
  refresh();
  auto alone_steps = [&](size_t i) {
    const Arm& arm = p.scene->arms[i];
    const double t = std::max(std::abs(goal[i].alpha - poses[i].alpha) / arm.alpha.max_speed,
                              std::abs(goal[i].beta - poses[i].beta) / arm.beta.max_speed);
    return static_cast<long>(std::floor(t / dt));
  };
  // The share of the pair budget each one's search of two at once last ran out of (0: it did not).
  std::vector<long> ran_out(n, 0);
  for (std::vector<size_t> todo = shortfall(); !todo.empty(); todo = shortfall()) {
    // Searches only for those whose surroundings changed since they last found nothing.
    // (One that could not arrive within the cap even alone, from when it stopped, is not asked.)
    std::vector<size_t> ask;
    for (size_t i : todo)
      if (stale[i] && moved[i] + alone_steps(i) <= max_steps) ask.push_back(i);
    long pair_nodes =
        std::min(kMaxPairNodes, pair_left / std::max<long>(1, static_cast<long>(ask.size())));
    long pair_greed = kPairGreed;
    if (ask.empty()) {
      // Once nothing else is left to try, those whose search of two at once ran out of its share
      // (a few hundred asked at once on SDSS-V 4921) again with a larger one: each one's share
      // only grows, so this ends.
      for (size_t i : todo)
        if (ran_out[i] > 0) ask.push_back(i);
      pair_nodes = std::min(kMaxRetryPairNodes,
                            pair_left / std::max<long>(1, static_cast<long>(ask.size())));
      pair_greed = kRetryPairGreed;
      std::erase_if(ask, [&](size_t i) { return ran_out[i] >= pair_nodes; });
      if (ask.empty()) break;
    }
    std::vector<std::optional<Action>> found(ask.size());
    // The budget shared evenly and counted after the round: the same for any thread count.
    const int timed_nodes = static_cast<int>(std::min<long>(
        kMaxTimedNodes, timed_left / std::max<long>(1, static_cast<long>(ask.size()))));
    std::vector<int> spent(ask.size(), 0);
    std::vector<long> pair_spent(ask.size(), 0);
    std::vector<std::vector<size_t>> in_way(ask.size());
    parallel_for(p.params.threads, static_cast<long>(ask.size()), 1, [&](long k) {
      found[k] = plan_action(p, ask[k], tr, moved, max_steps, timed_nodes, spent[k], pair_nodes,
                             pair_greed, pair_spent[k], poses, goal, short_of, in_way[k]);
    });
    // Those that found nothing fold their neighbours, the first in priority order while the
    // stage's tries last (decided before the searches: the same for any thread count).
    std::vector<size_t> helpless;
    for (size_t k = 0; k < ask.size(); ++k)
      if (!found[k]) helpless.push_back(k);
    helpless.resize(std::min<size_t>(helpless.size(), static_cast<size_t>(group_left)));
    group_left -= static_cast<long>(helpless.size());
    parallel_for(p.params.threads, static_cast<long>(helpless.size()), 1, [&](long k) {
      const size_t x = helpless[k];
      found[x] = group_action(p, ask[x], in_way[x], poses, goal, short_of);
    });
    for (int x : spent) timed_left -= x;
    for (long x : pair_spent) pair_left -= x;
    for (size_t k = 0; k < ask.size(); ++k) {
      stale[ask[k]] = 0;
      ran_out[ask[k]] = !found[k] && pair_spent[k] > pair_nodes - kMinPairNodes ? pair_nodes : 0;
    }
    // Accept, in priority order, the actions whose positioners cannot touch those of another.
    std::vector<uint8_t> busy(n, 0);
    int chosen = 0;
    for (auto& a : found) {
      if (!a) continue;
      bool free = true;
      for (const Part& part : a->parts) {
        free = free && !busy[part.who];
        for (int k : p.pairs_of[part.who]) free = free && !busy[p.other(k, part.who)];
      }
      if (!free) continue;
      // Only an action that brings someone home counts: one whose search stopped short of an
      // off-lattice goal would be found and accepted again every round, for ever.
      bool arrives = false;
      for (const Part& part : a->parts)
        arrives = arrives || (short_of[part.who] && part.path.back() == goal[part.who]);
      if (!arrives) continue;
      const std::optional<std::vector<Timed>> plan =
          schedule(p, tr, *a, moved, goal, max_steps, timed_left);
      if (!plan) continue;
      long end = 0;
      for (const Timed& t : *plan) end = std::max(end, t.end());
      if (end > max_steps) continue;
      extend(end + 1);
      for (const Timed& t : *plan) {
        busy[t.part->who] = 1;
        for (long k = t.start + 1; k < static_cast<long>(tr.samples()); ++k)
          set(k, t.part->who, pose_at(tr, {t}, t.part->who, k));
        moved[t.part->who] = std::max(moved[t.part->who], t.end());
      }
      out.stepped += a->stepped;
      out.folded += a->folded;
      ++chosen;
    }
    if (chosen == 0) continue;  // to those whose searches ran out, if any
    refresh();
    // Those near a positioner that moved search again.
    for (size_t i = 0; i < n; ++i) {
      if (!busy[i]) continue;
      stale[i] = 1;
      for (int k : p.pairs_of[i]) {
        const size_t j = p.other(k, i);
        stale[j] = 1;
        for (int k2 : p.pairs_of[j]) stale[p.other(k2, j)] = 1;
      }
    }
  }
  end_with_last_move(tr);
  for (size_t i = 0; i < n; ++i) out.brought += was_short[i] && poses[i] == goal[i];
  for (size_t i : shortfall())
    if (!LatticeSearch(p, i, poses, movable_neighbours(p, i)).path(poses[i], goal[i], kMaxNodes))
      out.walled_in.push_back(i);
  return out;
}

}  // namespace fibertwin
