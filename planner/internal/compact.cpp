#include "planner/internal/compact.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <unordered_map>

#include "planner/internal/descent.h"
#include "planner/internal/guard.h"
#include "planner/internal/timed_search.h"

namespace fibertwin {

namespace {

// Positioners planned again for one shift: beyond this many the shift is not tried.
constexpr size_t kMaxEarly = 40;
// States one of their timed searches may expand. 20000 until 2026-12-25 (docs/performance.md,
// "Compaction's searches given room"): SDSS-V's moves are longer in samples than MOONS's, and at
// 20000 states with 600 per positioner its searches ran out where a way was there (20 fields of
// 271: 1.88 lower bounds on average, 1.52 at 80000 and 2400).
constexpr int kMaxNodes = 80000;
// Orders in which those planned again are tried for one shift: the longest moves first, then the
// one that found no way first. Of two that must pass in one order (one arrives home through where
// the other will stand), the longest-first order often places the wrong one first (100 MOONS
// fields of docs/performance.md: 8 moves shorter, seed 44 open 1.70 to 1.40 lower bounds).
constexpr int kOrders = 2;
// Rungs of the ladder tried (8 before shifts of their own, which make more rungs worth a try:
// with those alone, 100 fields end at 1.91 lower bounds on average at 8 rungs, 1.73 at 16).
constexpr int kMaxRungs = 16;
// States all of compaction's searches may expand, per positioner of the field, over all climbs:
// the cost stays O(N) however many shifts fail (at 20000 states a search: 300 lost 0.09 bounds on
// seeds 1-20, 900 gained nothing).
constexpr long kBudgetPerPositioner = 2400;
// The same for the searches of orders after the first (kOrders), apart: drawn from the first
// order's budget, they left later climbs short of states (at 20000 states a search, SDSS-V 271
// seed 3: 1.50 to 1.70 lower bounds; apart, 1.47).
constexpr long kReorderBudgetPerPositioner = 600;
constexpr long kNever = LONG_MAX;  // move_starts() of one that never moves

// `i`'s move to `stop` in `tr` with `shift` samples of its longest wait left out: what comes
// after the wait keeps its timing relative to everyone shifted by `shift`, what comes before it
// keeps its own. Empty when no wait is that long. (Taking the samples from the earliest or the
// latest waits instead changed 2 of 100 fields, one for the worse: docs/performance.md.)
StepPath without_wait(const Trajectory& tr, size_t i, long stop, long shift) {
  long begin = 0, length = 0;
  for (long k = 0; k <= stop;) {
    long e = k;
    while (e < stop && tr.pose(static_cast<size_t>(e + 1), i) == tr.pose(static_cast<size_t>(k), i))
      ++e;
    if (e - k > length) begin = k, length = e - k;
    k = e + 1;
  }
  if (length < shift) return {};
  StepPath path;
  for (long k = 0; k <= stop; ++k)
    if (k <= begin || k > begin + shift) path.push_back(tr.pose(static_cast<size_t>(k), i));
  return path;
}

// Each positioner's move shifted earlier by a number of samples of its own: positioner i at
// sample k is where the way back had it at k + shift[i], holding its end after.
struct Shifted {
  const Trajectory& tr;
  const std::vector<long>& shift;
  long last;
  // The sample of `tr` where positioner i is at sample k.
  long sample(size_t i, long k) const { return std::min(k + shift[i], last); }
  JointPose at(size_t i, long k) const { return tr.pose(static_cast<size_t>(sample(i, k)), i); }
};

// The frames of each positioner at every sample of one trajectory, each computed once, when
// first asked for: the pairs of one positioner, at every shift, ask for the same ones (the frames
// computed again were a fifth of the default field's plan). Only the samples from just before it
// first moves to where it stops are kept, only for those asked about, and only the directions
// (arm_frame_of makes the rest of them as arm_frame does, so they are the same to the bit).
class FrameCache {
 public:
  FrameCache(const Problem& p, const Trajectory& tr) : p_(p), tr_(tr), of_(p.size()) {}
  ArmFrame at(size_t i, long k) {
    Frames& f = of_[i];
    if (f.dirs.empty()) fill(i, f);
    const auto& [alpha_dir, beta_dir] =
        f.dirs[static_cast<size_t>(std::clamp(k, f.from, f.to) - f.from)];
    return arm_frame_of(p_.scene->arms[i], alpha_dir, beta_dir);
  }

 private:
  struct Frames {
    long from = 0, to = 0;  // before `from` it stands where it is at `from`, after `to` at `to`
    std::vector<std::pair<Vec2, Vec2>> dirs;
  };
  void fill(size_t i, Frames& f) const {
    const long last = static_cast<long>(tr_.samples()) - 1;
    const auto pose = [&](long k) { return tr_.pose(static_cast<size_t>(k), i); };
    while (f.from < last && pose(f.from + 1) == pose(0)) ++f.from;
    f.to = last;
    while (f.to > f.from && pose(f.to - 1) == pose(last)) --f.to;
    f.dirs.reserve(static_cast<size_t>(f.to - f.from + 1));
    for (long k = f.from; k <= f.to; ++k) {
      const ArmFrame a = arm_frame(p_.scene->arms[i], pose(k));
      f.dirs.emplace_back(a.alpha_dir, a.beta_dir);
    }
  }
  const Problem& p_;
  const Trajectory& tr_;
  std::vector<Frames> of_;
};

// Does pair `pk` keep the guard's rule at every step with its two members shifted as `sh` has
// them? Before the first of them moves both hold their starts, after the last stops their ends:
// poses the way back already had side by side.
bool pair_clear(const Problem& p, const Shifted& sh, FrameCache& frames, int pk,
                const std::vector<long>& first, const std::vector<long>& stops) {
  const auto [ia, ib] = p.pairs[static_cast<size_t>(pk)];
  const size_t a = static_cast<size_t>(ia), b = static_cast<size_t>(ib);
  const long from = std::max(0L, std::min(first[a] - sh.shift[a], first[b] - sh.shift[b]));
  const long to = std::max(stops[a] - sh.shift[a], stops[b] - sh.shift[b]);
  const Arm& arm_a = p.scene->arms[a];
  const Arm& arm_b = p.scene->arms[b];
  for (long k = from; k < to; ++k) {
    const Motion ma{&arm_a, sh.at(a, k), sh.at(a, k + 1)};
    const Motion mb{&arm_b, sh.at(b, k), sh.at(b, k + 1)};
    if (!pair_step_clear(p, ma, frames.at(a, sh.sample(a, k)), mb, frames.at(b, sh.sample(b, k))))
      return false;
  }
  return true;
}

// What pair_clear said of a pair at two shifts, on one trajectory: the rungs of one climb ask the
// same again (SDSS-V 1027: about half of 277 000 looks).
struct LookKey {
  int pair;
  long shift_a, shift_b;
  bool operator==(const LookKey&) const = default;
};
struct LookHash {
  size_t operator()(const LookKey& k) const {
    uint64_t h = static_cast<uint64_t>(k.pair) * 0x9e3779b97f4a7c15ULL;
    h ^= static_cast<uint64_t>(k.shift_a) + 0xbf58476d1ce4e5b9ULL + (h << 6) + (h >> 2);
    h ^= static_cast<uint64_t>(k.shift_b) + 0x94d049bb133111ebULL + (h << 6) + (h >> 2);
    return static_cast<size_t>(h);
  }
};
using PairLooks = std::unordered_map<LookKey, bool, LookHash>;

// Shifts for a move that ends at sample `end`: every positioner shifted by as much as it can up
// to `common` (one shift keeps the timing between two, so every check of the guard between
// them), then, where two shifted differently break the guard's rule, the one shifted less moved
// up to the other, or the other down to it, within what each allows (no earlier than its start,
// no later than `end`). Those no shift fits are marked in `again`, to be planned anew. False if
// the shifts do not settle.
bool settle_shifts(const Problem& p, const Trajectory& tr, const std::vector<long>& first,
                   const std::vector<long>& stops, long end, long common, std::vector<long>& shift,
                   std::vector<uint8_t>& again, PairLooks& looks, FrameCache& frames) {
  const size_t n = p.size();
  const long last = static_cast<long>(tr.samples()) - 1;
  std::vector<long> need(n, 0);
  shift.assign(n, 0);
  again.assign(n, 0);
  std::vector<size_t> todo;
  for (size_t i = 0; i < n; ++i) {
    if (first[i] == kNever) continue;  // never moves: no shift changes where it is
    need[i] = std::max(0L, stops[i] - end);
    shift[i] = std::min(common, first[i]);
    if (shift[i] < need[i]) again[i] = 1;
    if (shift[i] < common) todo.push_back(i);
  }
  const Shifted sh{tr, shift, last};
  std::vector<uint8_t> queued(n, 0);
  for (size_t i : todo) queued[i] = 1;
  long changes = 0, marked = std::count(again.begin(), again.end(), 1);
  std::vector<int8_t> way(n, 0);
  while (!todo.empty()) {
    const size_t i = todo.back();
    todo.pop_back();
    queued[i] = 0;
    if (again[i]) continue;
    for (int pk : p.pairs_of[i]) {
      const size_t j = p.other(pk, i);
      if (again[i]) break;
      if (again[j] || first[j] == kNever || shift[i] == shift[j]) continue;
      const auto [ia, ib] = p.pairs[static_cast<size_t>(pk)];
      const auto [look, fresh] = looks.try_emplace(LookKey{pk, shift[ia], shift[ib]}, false);
      if (fresh) look->second = pair_clear(p, sh, frames, pk, first, stops);
      if (look->second) continue;
      const size_t lo = shift[i] < shift[j] ? i : j, hi = lo == i ? j : i;
      size_t moved;
      // Each positioner's shift only ever goes one way, so the shifts settle.
      if (shift[hi] <= first[lo] && way[lo] >= 0) {
        shift[lo] = shift[hi];
        moved = lo;
        way[lo] = 1;
      } else if (shift[lo] >= need[hi] && way[hi] <= 0) {
        shift[hi] = shift[lo];
        moved = hi;
        way[hi] = -1;
      } else {
        again[hi] = 1;
        if (++marked > static_cast<long>(kMaxEarly)) return false;
        continue;
      }
      if (++changes > 8 * static_cast<long>(n)) return false;
      if (!queued[moved]) queued[moved] = 1, todo.push_back(moved);
    }
  }
  return true;
}

// States the timed searches may still expand: those of the first order tried for a shift, and
// those of the others (kOrders).
struct Budget {
  long first_order, other_orders;
};

// One positioner's way found, or not, among its neighbours moving as `around` has them (sample by
// sample, neighbour after neighbour): the same moves around it give the same answer, so the
// second try of a rung (the common shift) asks again only where they differ. On the 100 fields
// the two tries mostly failed at the same positioner in the same surroundings.
struct Tried {
  size_t mover;
  std::vector<JointPose> around;
  std::optional<StepPath> path;
  int cap;  // the states its search was allowed (0: none was run)
  int spent;
};

// The timed searches of one compact() call, remembered over its rungs and climbs: a climb that
// saved a sample or two asks most of the last climb's searches again among the same moves (the
// default field's second compaction: 60 000 states again, a tenth of the plan). An answer is
// reused only where the search, run again with the cap it is given now, would give it: the same
// path and the same count of states, so the budget and the plan are what they were without it.
class SearchMemo {
 public:
  std::optional<StepPath> path(const TimedSearch& search, size_t mover, const JointPose& from,
                               const JointPose& to, long end, int cap,
                               const std::vector<JointPose>& around, int& spent) {
    const uint64_t key = digest(mover, from, to, end, around, 0x9e3779b97f4a7c15ULL);
    const uint64_t check = digest(mover, from, to, end, around, 0xc2b2ae3d27d4eb4fULL);
    std::vector<Entry>& bucket = entries_[key];
    auto e = std::find_if(bucket.begin(), bucket.end(),
                          [&](const Entry& x) { return x.check == check; });
    if (e != bucket.end()) {
      // A search pops the same states in the same order whatever its cap: within a cap smaller
      // than what it took, it stops after cap + 1 of them, empty-handed.
      const bool known = e->found || e->spent <= e->cap || cap <= e->cap;
      if (known && cap < e->spent) {
        spent = cap + 1;
        return std::nullopt;
      }
      // A path is proved again (two digests alike by chance must not place a colliding move).
      if (known && !e->found) {
        spent = e->spent;
        return std::nullopt;
      }
      if (known && search.follows(e->path, 0)) {
        spent = e->spent;
        return e->path;
      }
    }
    std::optional<StepPath> out = search.path(from, 0, to, end, cap, &spent);
    Entry fresh{check, cap, spent, out.has_value(), out ? *out : StepPath{}};
    if (e != bucket.end())
      *e = std::move(fresh);
    else
      bucket.push_back(std::move(fresh));
    return out;
  }

 private:
  struct Entry {
    uint64_t check;
    int cap, spent;
    bool found;
    StepPath path;
  };
  static uint64_t digest(size_t mover, const JointPose& from, const JointPose& to, long end,
                         const std::vector<JointPose>& around, uint64_t h) {
    auto mix = [&h](uint64_t v) {
      h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
      h *= 0xff51afd7ed558ccdULL;
      h ^= h >> 33;
    };
    auto bits = [](double d) {
      uint64_t u;
      std::memcpy(&u, &d, sizeof u);
      return u;
    };
    mix(mover);
    mix(static_cast<uint64_t>(end));
    for (const JointPose* q : {&from, &to}) mix(bits(q->alpha)), mix(bits(q->beta));
    for (const JointPose& q : around) mix(bits(q.alpha)), mix(bits(q.beta));
    return h;
  }
  std::unordered_map<uint64_t, std::vector<Entry>> entries_;
};

// The move ending at sample `end` with every positioner not `again` shifted as `shifts` has it
// and those `again` planned anew, one after another, the longest moves first: each as it moved
// before if that still keeps clear and ends in time, else with its longest wait shortened by
// `common`, else by a timed search among the others as they now move (within `budget` states,
// which it spends). Where one finds no way, the same again with it first (kOrders). None if one
// still finds no way.
std::optional<Trajectory> fit(const Problem& p, const Trajectory& tr,
                              const std::vector<long>& first, const std::vector<long>& stops,
                              long end, long common, const std::vector<long>& shifts,
                              const std::vector<uint8_t>& again, Budget& budget,
                              std::vector<Tried>& tried, SearchMemo& memo) {
  const size_t n = p.size();
  const long last = static_cast<long>(tr.samples()) - 1;
  const double dt = tr.times[1] - tr.times[0];
  std::vector<size_t> early;
  for (size_t i = 0; i < n; ++i)
    if (again[i]) early.push_back(i);
  // The longest moves first: the hardest to fit, so a shift that fails fails soon.
  std::sort(early.begin(), early.end(),
            [&](size_t a, size_t b) { return first[a] != first[b] ? first[a] < first[b] : a < b; });
  const Shifted sh{tr, shifts, last};
  // The move being fitted: everyone shifted, but those planned again, who hold their start until
  // their turn and then take their way (`own`). Made whole only once it fits: at 20000
  // positioners, copying it for every rung tried was a third of the plan.
  std::unordered_map<size_t, StepPath> own;
  for (size_t i : early) own[i] = StepPath{tr.pose(0, i)};
  auto pose_at = [&](size_t i, long k) {
    if (const auto it = own.find(i); it != own.end())
      return it->second[std::min(static_cast<size_t>(k), it->second.size() - 1)];
    return sh.at(i, k);
  };
  auto put = [&](const StepPath& path, size_t i) { own[i] = path; };
  long* left = &budget.first_order;
  // Places `i` (its way into `own`), its search spending `*left`; false if it finds none.
  auto place = [&](size_t i) {
    const int cap = *left > 0 ? static_cast<int>(std::min<long>(kMaxNodes, *left)) : 0;
    std::vector<JointPose> around;
    for (int pk : p.pairs_of[i])
      for (long k = 0; k <= end; ++k) around.push_back(pose_at(p.other(pk, i), k));
    const auto seen = std::find_if(tried.begin(), tried.end(), [&](const Tried& t) {
      return t.mover == i && t.around == around &&
             (t.path ? t.cap == 0 || t.spent <= cap : t.cap >= cap);
    });
    if (seen != tried.end()) {
      if (seen->path) put(*seen->path, i);
      return seen->path.has_value();
    }
    std::optional<StepPath> path;
    const TimedSearch search(p, i, end + 1, pose_at);
    const long stop = stops[i];
    int spent = 0;
    if (stop <= end) {
      StepPath before;
      for (long k = 0; k <= stop; ++k) before.push_back(tr.pose(static_cast<size_t>(k), i));
      if (search.follows(before, 0)) path = std::move(before);
    }
    // A turn at the fold first, then the way back's move from its time: the later part as timed
    // as everyone shifted by `common`.
    if (!path) {
      StepPath shorter = without_wait(tr, i, stop, common);
      if (!shorter.empty() && static_cast<long>(shorter.size()) <= end + 1 &&
          search.follows(shorter, 0))
        path = std::move(shorter);
    }
    const bool searched = !path && cap > 0;
    if (searched) {
      path = memo.path(search, i, tr.pose(0, i), tr.pose(static_cast<size_t>(last), i), end, cap,
                       around, spent);
      *left -= spent;
    }
    tried.push_back({i, std::move(around), path, searched ? cap : 0, spent});
    if (path) put(*path, i);
    return path.has_value();
  };
  for (int order = 1;; ++order) {
    size_t placed = 0;
    while (placed < early.size() && place(early[placed])) ++placed;
    if (placed == early.size()) {
      Trajectory out;
      out.positioners = n;
      out.alpha.reserve((static_cast<size_t>(end) + 1) * n);
      out.beta.reserve((static_cast<size_t>(end) + 1) * n);
      std::vector<JointPose> poses(n);
      for (long k = 0; k <= end; ++k) {
        for (size_t i = 0; i < n; ++i) poses[i] = pose_at(i, k);
        record_sample(out, static_cast<double>(k) * dt, poses);
      }
      return out;
    }
    if (placed == 0 || order == kOrders) return std::nullopt;
    // The one that found no way goes first, those placed before it back to their starts.
    for (size_t m = 0; m < placed; ++m) put(StepPath{tr.pose(0, early[m])}, early[m]);
    left = &budget.other_orders;
    const auto at = early.begin() + static_cast<std::ptrdiff_t>(placed);
    std::rotate(early.begin(), at, at + 1);
  }
}

// One climb of the ladder on `tr`, its searches spending `budget`: the samples saved.
long compact_once(const Problem& p, Trajectory& tr, Budget& budget, SearchMemo& memo) {
  const size_t n = p.size();
  const long last = static_cast<long>(tr.samples()) - 1;
  if (last <= 0 || n == 0) return 0;
  const std::vector<long> first = move_starts(tr), stops = move_ends(tr);
  const double dt = tr.times[1] - tr.times[0];
  const long bound = static_cast<long>(std::ceil(p.lower_bound_s / dt - 1e-9));
  int rungs = 0;
  PairLooks looks;
  FrameCache frames(p, tr);
  for (long tenth = 10, before = -1;; ++tenth) {
    // The last sample within `tenth` tenths of the lower bound (rounded up, the rung of 1.5
    // bounds ended up to two samples later, 1.502-1.508 bounds on 11 of 100 fields), none before
    // the bound itself, and each a sample past the last at least: where a tenth of the bound is
    // less than a sample, the climb still ends.
    const long end =
        std::max({bound, before + 1,
                  static_cast<long>(std::floor(
                      p.lower_bound_s * static_cast<double>(tenth) / (10 * dt) + 1e-9))});
    if (end >= last) break;
    before = end;
    const long shift = last - end;
    // Shifts of their own first; where they leave someone without a way, the common shift with
    // every early mover planned again (as before commit 43ef366: never later than that alone,
    // while the budget lasts; it brought 2016 field 1 from 25.2 s to 17.2 s).
    bool counted = false;
    std::vector<Tried> tried;
    for (const bool own : {true, false}) {
      std::vector<long> shifts(n, 0);
      std::vector<uint8_t> again(n, 0);
      if (own) {
        if (!settle_shifts(p, tr, first, stops, end, shift, shifts, again, looks, frames)) continue;
      } else {
        for (size_t i = 0; i < n; ++i) {
          again[i] = first[i] < shift;
          if (!again[i]) shifts[i] = shift;
        }
      }
      if (static_cast<size_t>(std::count(again.begin(), again.end(), 1)) > kMaxEarly) continue;
      if (!counted && ++rungs > kMaxRungs) return 0;
      counted = true;
      std::optional<Trajectory> out =
          fit(p, tr, first, stops, end, shift, shifts, again, budget, tried, memo);
      if (!out) continue;
      tr = std::move(*out);
      return shift;
    }
  }
  return 0;
}

}  // namespace

// Climbs of the ladder (params.compact_passes), each on the move the last one shortened, until
// one saves nothing: a move compacted once has new early movers and new waits (on seeds 1-20 a
// second climb took the makespan from 1.69 to 1.51 lower bounds on average, a third to 1.505).
long compact(const Problem& p, Trajectory& tr) {
  Budget budget{kBudgetPerPositioner * static_cast<long>(p.size()),
                kReorderBudgetPerPositioner * static_cast<long>(p.size())};
  long saved = 0;
  SearchMemo memo;
  for (int pass = 0; pass < p.params.compact_passes; ++pass) {
    const long once = compact_once(p, tr, budget, memo);
    if (once == 0) break;
    saved += once;
  }
  return saved;
}

}  // namespace fibertwin
