// Integers from JSON. nlohmann's get<int>() casts a floating-point JSON number unchecked: 1e99 is
// undefined behaviour and 2.5 silently becomes 2 (found by fuzz_recorded). Every reader of an
// integer goes through json_integer instead.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <type_traits>

#include "models/error.h"

namespace fibertwin {

/// `value` as a T: an integer JSON number, or an integral floating-point one (3.0), within T's
/// range. Throws InputError("`where`: expected an integer ...") otherwise.
template <typename T, typename Json>
T json_integer(const Json& value, const std::string& where) {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>);
  using Limits = std::numeric_limits<T>;
  auto bad = [&]() -> InputError {
    return InputError(where + ": expected an integer in [" + std::to_string(Limits::min()) + ", " +
                      std::to_string(Limits::max()) + "], got " + value.dump());
  };
  if (value.is_number_unsigned()) {
    const uint64_t u = value.template get<uint64_t>();
    if (u > static_cast<uint64_t>(Limits::max())) throw bad();
    return static_cast<T>(u);
  }
  if (value.is_number_integer()) {
    const int64_t i = value.template get<int64_t>();
    if constexpr (std::is_unsigned_v<T>) {
      if (i < 0 || static_cast<uint64_t>(i) > static_cast<uint64_t>(Limits::max())) throw bad();
    } else {
      if (i < static_cast<int64_t>(Limits::min()) || i > static_cast<int64_t>(Limits::max()))
        throw bad();
    }
    return static_cast<T>(i);
  }
  if (value.is_number_float()) {
    const double d = value.template get<double>();
    // The range test is on doubles, with the upper end exclusive at 2^digits: exact for every T.
    const double top = std::ldexp(1.0, Limits::digits);
    if (!(d == std::floor(d)) || d < static_cast<double>(Limits::min()) || d >= top) throw bad();
    return static_cast<T>(d);
  }
  throw bad();
}

}  // namespace fibertwin
