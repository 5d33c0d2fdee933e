#include "regard/ingest/checks.h"

#include <algorithm>
#include <cmath>

namespace regard::ingest {

std::string TimestampCheckOptions::Check() const {
  if (clock_jumps == AnomalyPolicy::kRepair)
    return "timestamps.clock_jumps: kRepair is not offered (use kWarn or kError)";
  if (!(clock_jump_factor > 1)) return "timestamps.clock_jump_factor: must be > 1";
  if (!(min_clock_jump_ms >= 0)) return "timestamps.min_clock_jump_ms: must be >= 0";
  if (!(gap_factor > 1)) return "timestamps.gap_factor: must be > 1";
  return "";
}

namespace {
// The q-quantile (0..1) of v by nearest rank; v is reordered.
Duration Quantile(std::vector<Duration>& v, double q) {
  if (v.empty()) return 0;
  auto k = static_cast<std::size_t>(std::llround(q * static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
}  // namespace

TimestampReport MeasureTimestamps(const std::vector<Timestamp>& samples, const std::vector<Timestamp>& pauses,
                                  const TimestampCheckOptions& o) {
  TimestampReport r;
  r.samples = static_cast<std::int64_t>(samples.size());
  if (samples.size() < 2) return r;
  std::vector<Duration> steps;
  steps.reserve(samples.size());
  for (std::size_t i = 1; i < samples.size(); ++i) {
    Duration d = samples[i] - samples[i - 1];
    if (d > 0) steps.push_back(d);
  }
  r.median_step = Quantile(steps, 0.5);
  const Duration q1 = Quantile(steps, 0.25), q3 = Quantile(steps, 0.75);
  r.step_iqr_ms = ToMilliseconds(q3 - q1);
  r.step_p05_ms = ToMilliseconds(Quantile(steps, 0.05));
  r.step_p95_ms = ToMilliseconds(Quantile(steps, 0.95));
  r.measured_rate_hz = r.median_step > 0 ? 1e9 / static_cast<double>(r.median_step) : 0;

  std::vector<Timestamp> sorted_pauses = pauses;
  std::sort(sorted_pauses.begin(), sorted_pauses.end());
  const double jump =
      std::max(o.clock_jump_factor * static_cast<double>(r.median_step), o.min_clock_jump_ms * 1e6);
  const double gap = o.gap_factor * static_cast<double>(r.median_step);
  constexpr std::size_t kFirst = 5;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    const Timestamp a = samples[i - 1], b = samples[i];
    const Duration d = b - a;
    if (d < 0) {
      if (r.first_non_monotonic.size() < kFirst)
        r.first_non_monotonic.push_back(static_cast<std::int64_t>(i));
      ++r.non_monotonic;
      continue;
    }
    if (d == 0) {
      if (r.first_duplicates.size() < kFirst) r.first_duplicates.push_back(static_cast<std::int64_t>(i));
      ++r.duplicates;
      continue;
    }
    // A declared pause between the two samples: a new block, not an anomaly.
    auto p = std::upper_bound(sorted_pauses.begin(), sorted_pauses.end(), a);
    if (p != sorted_pauses.end() && *p <= b) continue;
    r.longest_step = std::max(r.longest_step, d);
    if (static_cast<double>(d) > gap) ++r.gaps;
    if (static_cast<double>(d) > jump) {
      if (r.first_jumps.size() < kFirst) r.first_jumps.push_back(static_cast<std::int64_t>(i));
      ++r.clock_jumps;
    }
  }
  return r;
}

}  // namespace regard::ingest
