// Time in regard: int64 nanoseconds on the recording's own clock (the clock is named in
// RecordingInfo::clock). Seconds, milliseconds and vendor ticks are converted only at the edges.
#pragma once

#include <cmath>
#include <cstdint>

namespace regard {

// A point in time, in nanoseconds on the recording's clock.
using Timestamp = std::int64_t;
// A span of time in nanoseconds.
using Duration = std::int64_t;

inline constexpr Duration kNanosecondsPerSecond = 1'000'000'000;
inline constexpr Duration kNanosecondsPerMillisecond = 1'000'000;
inline constexpr Duration kNanosecondsPerMicrosecond = 1'000;

// Division (not multiplication by 1e-9) rounds correctly: 210'000'000 ns is exactly 0.21 s.
constexpr double ToSeconds(Duration ns) { return static_cast<double>(ns) / 1e9; }
constexpr double ToMilliseconds(Duration ns) { return static_cast<double>(ns) / 1e6; }

// Rounds to the nearest nanosecond. Seconds as double keep nanoseconds exact only up to ~1e7 s;
// vendor clocks beyond that (Unix time in seconds) lose sub-microsecond digits, which no eye
// tracker resolves anyway.
inline Timestamp FromSeconds(double s) { return static_cast<Timestamp>(std::llround(s * 1e9)); }
inline Timestamp FromMilliseconds(double ms) { return static_cast<Timestamp>(std::llround(ms * 1e6)); }
inline Timestamp FromMicroseconds(double us) { return static_cast<Timestamp>(std::llround(us * 1e3)); }

// The times a file may hold: finite and within ±kMaxTimeNs of its clock's zero (about 126 years,
// so that Unix times in nanoseconds fit). Readers take anything else (NaN, ±inf, 1e308, 2^63) as a
// malformed row rather than a sample "over −9223370818.94 s".
inline constexpr double kMaxTimeNs = 4e18;
// `value` in units of `ns_per_unit` nanoseconds (1e9 for seconds) as a Timestamp, if it is such a
// time; false otherwise (and *out untouched).
inline bool ToTimestamp(double value, double ns_per_unit, Timestamp* out) {
  const double ns = value * ns_per_unit;
  if (!(std::abs(ns) <= kMaxTimeNs)) return false;  // NaN fails the comparison too
  *out = static_cast<Timestamp>(std::llround(ns));
  return true;
}

}  // namespace regard
