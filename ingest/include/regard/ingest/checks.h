// Timestamp checks run on every recording after reading: order, duplicates, clock jumps and the
// measured sampling rate. Each finding is reported; what is repaired is an explicit policy.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/recording.h"

namespace regard::ingest {

enum class AnomalyPolicy {
  kWarn,    // keep the data as it is and report the finding (default)
  kError,   // fail the read
  kRepair,  // non-monotonic: stable-sort samples by time; duplicates: keep the first sample
};

struct TimestampCheckOptions {
  AnomalyPolicy non_monotonic = AnomalyPolicy::kWarn;
  AnomalyPolicy duplicates = AnomalyPolicy::kWarn;
  // A forward step longer than clock_jump_factor × the median step, and at least
  // min_clock_jump_ms, counts as a clock jump (recording pauses the file declares — EyeLink
  // END/START blocks — do not). kRepair is not offered for jumps: there is nothing to repair.
  AnomalyPolicy clock_jumps = AnomalyPolicy::kWarn;
  double clock_jump_factor = 50.0;
  double min_clock_jump_ms = 200.0;
  // A step longer than gap_factor × the median step is a gap (data loss, not a clock fault).
  double gap_factor = 1.5;

  std::string Check() const;  // "" or "field: rule"
};

struct TimestampReport {
  std::int64_t samples = 0;
  std::int64_t non_monotonic = 0;  // steps backwards
  std::int64_t duplicates = 0;     // steps of zero
  std::int64_t clock_jumps = 0;    // forward steps past the jump threshold
  std::int64_t gaps = 0;           // steps past gap_factor × median (jumps included)
  Duration longest_step = 0;
  Duration median_step = 0;
  double measured_rate_hz = 0;  // 1 / median step
  // Spread of the step: interquartile range and the 5th-95th percentile range, in ms.
  double step_iqr_ms = 0;
  double step_p05_ms = 0, step_p95_ms = 0;
  // Indices (into samples) of the first few anomalies, for messages.
  std::vector<std::int64_t> first_non_monotonic, first_duplicates, first_jumps;
  bool repaired_order = false;
  std::int64_t dropped_duplicates = 0;
};

// Measures the timestamps `times` (GazeSamples::time()). `pauses` are the times at which the file
// declares a new recording block (a step ending at such a time is no jump and no gap).
TimestampReport MeasureTimestamps(const std::vector<Timestamp>& times, const std::vector<Timestamp>& pauses,
                                  const TimestampCheckOptions& options);

}  // namespace regard::ingest
