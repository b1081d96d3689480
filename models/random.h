// Random numbers that are the same on every platform and standard library: the generated fields
// and the twin's faults and noise are reproducible from their seeds.
#pragma once

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <numbers>

namespace fibertwin {

/// Uniform double in [0, 1) from a 64-bit state (splitmix64), advancing the state.
inline double unit_uniform(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * 0x1.0p-53;
}

/// Counter-based: a uniform draw in [0, 1) that is a pure function of (seed, step, a, b), so a
/// run resumed from a checkpoint draws exactly what the uninterrupted run would have, with no
/// generator state to save.
inline double uniform_at(uint64_t seed, long step, uint64_t a, uint64_t b) {
  uint64_t state = seed;
  for (const uint64_t v : {static_cast<uint64_t>(step), a, b}) {
    (void)unit_uniform(state);
    state ^= v * 0xD1B54A32D192ED03ull;
  }
  return unit_uniform(state);
}

/// A standard normal draw from (seed, step, a, b), as `uniform_at` (Box-Muller).
inline double gaussian_at(uint64_t seed, long step, uint64_t a, uint64_t b) {
  const double u1 = uniform_at(seed, step, a, 2 * b), u2 = uniform_at(seed, step, a, 2 * b + 1);
  return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace fibertwin
