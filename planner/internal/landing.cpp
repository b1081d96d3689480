#include "planner/internal/landing.h"

#include <algorithm>
#include <cstdlib>

#include "models/error.h"

namespace fibertwin {

NextSteps next_steps(const JointDrive& d, int v) {
  NextSteps n;
  const int size = std::abs(v), sign = v < 0 ? -1 : 1;
  int lo = 0, hi = 0;
  if (size == 0) {
    lo = d.lo;
    hi = std::min(d.hi, d.change);
    n.back_lo = -hi;
    n.back_hi = -lo;
  } else {
    lo = std::max(d.lo, size - d.change);
    hi = std::min(d.hi, size + d.change);
  }
  n.lo = sign > 0 ? lo : -hi;
  n.hi = sign > 0 ? hi : -lo;
  n.rest = size <= d.change;
  return n;
}

int brake_step(const JointDrive& d, int v) {
  const int size = std::abs(v);
  if (size <= d.change) return 0;
  const int next = std::max(d.lo, size - d.change);
  return v < 0 ? -next : next;
}

long brake_distance(const JointDrive& d, int v) {
  long total = 0;
  for (int s = brake_step(d, v); s != 0; s = brake_step(d, s)) total += s;
  return total;
}

LandingTable::LandingTable(const JointDrive& d) : cap_(40L * d.hi), hi_(d.hi) {
  FIBERTWIN_DEMAND(d.lo >= 1 && d.lo <= std::min(d.hi, d.change), "LandingTable: bad rules");
  ok_.assign(static_cast<size_t>(d.hi + 1) * static_cast<size_t>(cap_ + 1), 0);
  for (int v = 0; v <= d.hi; ++v) {
    uint8_t* row = &ok_[static_cast<size_t>(v) * static_cast<size_t>(cap_ + 1)];
    if (v <= d.change) row[0] = 1;
    // m segments s_1..s_m in [lo, hi], each within `change` of the one before (s_0 = v) and
    // s_m within `change` of rest. Every such sequence lies between the slowest (brake as hard as
    // allowed) and the fastest (accelerate while a stop by the end stays possible), and every
    // whole total between theirs is reached by raising one segment at a time.
    for (long m = 1;; ++m) {
      long least = 0, most = 0;
      long low = v, high = v;
      bool feasible = true;
      for (long i = 1; i <= m; ++i) {
        low = std::max<long>(d.lo, low - d.change);
        high = std::min<long>({d.hi, high + d.change, d.change * (m - i + 1)});
        if (low > high) {
          feasible = false;
          break;
        }
        least += low;
        most += high;
      }
      if (feasible && low > d.change) feasible = false;
      if (least > cap_ || (!feasible && m * d.lo > cap_)) break;
      if (!feasible) continue;
      for (long x = least; x <= std::min(most, cap_); ++x) row[x] = 1;
    }
    // The last stretch must be all reachable, or beyond the cap would be guessed.
    for (long x = cap_ - 2L * d.hi; x <= cap_; ++x)
      FIBERTWIN_DEMAND(row[x], "LandingTable: a gap at the end of the table");
  }
}

bool LandingTable::can_land(int v, long d) const {
  if (v < 0 || v > hi_ || d < 0) return false;
  if (d > cap_) return true;
  return ok_[static_cast<size_t>(v) * static_cast<size_t>(cap_ + 1) + static_cast<size_t>(d)] != 0;
}

}  // namespace fibertwin
