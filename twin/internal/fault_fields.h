// What the closed loop learns about each injected fault, field by field: the checkpoint stores
// these fields and the twin report prints them, under the same names, from this one table.
#pragma once

// Private to twin/ and its tests (CMakeLists.txt: fibertwin_internal_access).
#ifndef FIBERTWIN_INTERNAL_TWIN
#error "twin/internal/ is private to twin/ and its tests: include a public header"
#endif

#include <variant>

#include "twin/closed_loop.h"

namespace fibertwin {

struct FaultField {
  const char* name;
  std::variant<bool FaultReport::*, int FaultReport::*, double FaultReport::*> member;
  /// Whether the report shows it for this fault (the checkpoint keeps every field).
  bool (*reported)(const FaultReport&);
};

namespace fault_fields_detail {
inline bool followed(const FaultReport& f) {
  return f.fault.kind != Fault::Kind::kDisabled;
}
inline bool seen(const FaultReport& f) {
  return followed(f) && f.detected;
}
inline bool on_the_link(const FaultReport& f) {
  return f.fault.kind == Fault::Kind::kDropped || f.fault.kind == Fault::Kind::kDelayed;
}
}  // namespace fault_fields_detail

inline constexpr FaultField kFaultFields[] = {
    {"detected", &FaultReport::detected, fault_fields_detail::followed},
    {"detected_s", &FaultReport::detected_s, fault_fields_detail::seen},
    {"retries", &FaultReport::retries, fault_fields_detail::followed},
    {"commands_dropped", &FaultReport::commands_dropped, fault_fields_detail::on_the_link},
    {"commands_delayed", &FaultReport::commands_delayed, fault_fields_detail::on_the_link},
    {"commands_late", &FaultReport::commands_late, fault_fields_detail::on_the_link},
};

}  // namespace fibertwin
