// Locale-independent, deterministic number formatting: every text output of fibertwin writes its
// numbers with it, so a file is the same bytes on any machine and locale.
#pragma once

#include <charconv>
#include <string>
#include <system_error>

#include "models/error.h"

namespace fibertwin {

/// `value` with exactly `decimals` decimals; "-0.000" is written as "0.000".
inline std::string fixed(double value, int decimals) {
  // std::to_chars is printf's "%.*f" (the same correctly rounded digits) without its locale and
  // parsing: a 1051-positioner trajectory writes in a third of the time.
  char buffer[400];
  const auto [end, error] =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::fixed, decimals);
  FIBERTWIN_DEMAND(error == std::errc(), "fixed: the number does not fit its buffer");
  std::string s(buffer, end);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

}  // namespace fibertwin
