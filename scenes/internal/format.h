// Locale-independent, deterministic number formatting for fibertwin's text outputs.
#pragma once

#include <cstdio>
#include <string>

namespace fibertwin {

/// `value` with exactly `decimals` decimals; "-0.000" is written as "0.000".
inline std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  std::string s(buffer);
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

}  // namespace fibertwin
