// Internal building blocks shared by the detectors.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "regard/fixations/detect.h"

namespace regard::fixations::detail {

// Directions after gap fill-in and moving-median noise reduction (IvtOptions), and which samples
// are usable: ok[i] is 0 (not usable: invalid, a blink), 1 (usable, continuing the run of usable
// samples before it) or 2 (usable, starting a new run: after an unusable sample, a time step back,
// or a step longer than the gap fill-in allows — a recording pause). Windows never span a run start.
struct Prepared {
  std::vector<Vec3f> direction;
  std::vector<char> ok;
  bool joined(std::size_t i) const { return i > 0 && ok[i] == 1; }  // usable and continues i - 1
};
Prepared Prepare(const GazeAngles& a, const std::vector<SampleClass>& labels, const IvtOptions& o);

// Whether each usable sample's windowed angular velocity exceeds threshold_deg_s: calls
// fast(i, above) in sample order for every usable sample that has a neighbour in its run.
template <class Fn>
void ForEachVelocity(const GazeAngles& a, const Prepared& p, double window_ms, double threshold_deg_s,
                     Fn&& fast);

// The longest step between consecutive samples that an event may span.
inline Duration MaxStep(const GazeAngles& a, double max_gap_ms) {
  return static_cast<Duration>(max_gap_ms * 1e6) + a.sample_period;
}

// What a person should know of how the recording suits the detector, appended to `warnings`:
// data loss over 20 % (lost samples other than blinks), time steps back and pauses longer than
// `max_step` (no event spans either), and a sampling rate too slow for the velocity window
// (`velocity_window_ms` > 0: I-VT, I-VDT), the moving median (`median_samples` > 1) or the
// shortest event (`min_event_ms`, which should hold at least `min_event_samples` samples).
struct RateLimits {
  Duration max_step = 0;
  double velocity_window_ms = 0;
  int median_samples = 0;
  double min_event_ms = 0;
  int min_event_samples = 2;
  const char* min_event_key = "";
};
void AddWarnings(const GazeAngles& a, const RateLimits& limits, std::vector<std::string>* warnings);

// I-DT over the samples with usable[i] set; a window never spans a sample with barrier[i] set (a
// blink, a saccade) nor a run of unusable samples longer than o.max_gap_ms. Sets labels of the
// fixations found to kFixation and appends each fixation's first sample (and the sample after its
// last) to `starts`.
void IdtCore(const GazeAngles& a, const std::vector<char>& usable, const std::vector<char>& barrier,
             const IdtOptions& o, std::vector<SampleClass>* labels, std::vector<std::size_t>* starts);

// The median of the sorted values v[0, n) (n > 0; the mean of the middle two for even n) and their
// median absolute deviation from it (unscaled), in O(n) on the sorted values.
void MedianAndMad(const float* sorted, std::size_t n, double* median, double* mad);

template <class Fn>
void ForEachVelocity(const GazeAngles& a, const Prepared& p, double window_ms, double threshold_deg_s,
                     Fn&& fast) {
  const std::size_t n = a.size();
  const std::vector<Timestamp>& t = a.time;
  const std::vector<char>& ok = p.ok;
  const auto half_window = static_cast<Duration>(window_ms * 0.5e6);
  const double rad_per_ns = DegToRad(threshold_deg_s) * 1e-9;
  std::size_t run_start = 0, lo = 0, hi = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!ok[i]) continue;
    if (!p.joined(i)) run_start = lo = hi = i;
    while (lo < i && t[i] - t[lo] > half_window) ++lo;
    if (hi < i) hi = i;
    while (hi + 1 < n && p.joined(hi + 1) && t[hi + 1] - t[i] <= half_window) ++hi;
    std::size_t a0 = std::max(lo, run_start), b0 = hi;
    if (a0 == i && i > run_start) a0 = i - 1;  // the window holds no earlier sample: use the adjacent one
    if (b0 == i && i + 1 < n && p.joined(i + 1)) b0 = i + 1;
    if (a0 == b0 || t[b0] <= t[a0]) continue;  // a lone sample: no velocity
    // angle(a0, b0) > theta, with theta the angle the threshold allows over the time between them,
    // tested without trigonometry: atan2(|c|, d) > theta  <=>  d <= 0 or |c|² > d² tan² theta.
    const Vec3f &da = p.direction[a0], &db = p.direction[b0];
    const double theta = rad_per_ns * static_cast<double>(t[b0] - t[a0]);
    const Vec3f c = glm::cross(da, db);
    const double c2 = glm::dot(c, c), d = glm::dot(da, db);
    bool above;
    if (theta >= 0.35) {  // beyond 20°: the exact angle
      above = std::atan2(std::sqrt(c2), d) > theta;
    } else {
      const double t2 = theta * theta,
                   tan_theta = theta * (1 + t2 * (1.0 / 3 + t2 * (2.0 / 15)));  // < 1e-7 relative
      above = d <= 0 || c2 > d * d * tan_theta * tan_theta;
    }
    fast(i, above);
  }
}

}  // namespace regard::fixations::detail
