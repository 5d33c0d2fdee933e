// Internal building blocks shared by the detectors.
#pragma once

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

// Whether each usable sample's windowed angular velocity exceeds threshold_deg_s: 1 above, 0 at or
// below, -1 where it has no neighbour (or is not usable).
void VelocityAbove(const GazeAngles& a, const Prepared& p, double window_ms, double threshold_deg_s,
                   std::vector<signed char>* above);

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

}  // namespace regard::fixations::detail
