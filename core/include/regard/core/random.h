// Random numbers that are the same on every platform, for generators with planted truth (scenes,
// looks, studies): std::mt19937_64's output is fixed by the standard, its distributions are not, so
// these draw from its bits directly.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

namespace regard {

// Uniform in [0, 1) from the 53 high bits.
inline double U01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }
inline double Uniform(std::mt19937_64& g, double lo, double hi) { return lo + (hi - lo) * U01(g); }
// An integer in [0, n).
inline int Below(std::mt19937_64& g, int n) { return static_cast<int>(U01(g) * n); }
// Normal with mean 0 and standard deviation sd (Box–Muller).
inline double Normal(std::mt19937_64& g, double sd) {
  const double u = 1.0 - U01(g), v = U01(g);
  return sd * std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * 3.14159265358979323846 * v);
}

}  // namespace regard
