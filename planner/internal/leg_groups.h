// The drive's later legs joined group by group (planner/drive.h): where the drive leaves units
// holding each other, the next leg plans them again from where they stand; each group of units
// that moves in it starts once it and its neighbours have stopped, not once the whole plane has.
#pragma once

// Private to planner/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_PLANNER
#error "planner/internal/ is private to planner/ and its tests: include a public header"
#endif

#include <cstdint>
#include <vector>

#include "scenes/trajectory.h"

namespace fibertwin {

/// The first sample of `tr` from which `group` may run a leg of its own: every unit of it has
/// held for one segment (a leg starts from rest) and every neighbour (`near`, the units it can
/// touch) has stopped. `ends` is move_ends(tr).
long group_start(const std::vector<long>& ends, const std::vector<std::vector<size_t>>& near,
                 const std::vector<size_t>& group);

/// `next`, a leg driven from where `tr` ends, joined to `tr`: the units that move in it, grouped
/// by `near`, each group started at its group_start. Collision free where `tr` and `next` are:
/// from then on the group's neighbours hold where `next` has them (a neighbour that moved in it
/// would be in the group), and no other unit can touch it. A group that would end past sample
/// `segments` is left out and holds where `tr` leaves it; placed[i] says whose leg was joined.
/// The move ends with its last motion; `segment_s` is the time between samples.
Trajectory join_groups(const Trajectory& tr, const Trajectory& next,
                       const std::vector<std::vector<size_t>>& near, long segments,
                       double segment_s, std::vector<uint8_t>& placed);

}  // namespace fibertwin
