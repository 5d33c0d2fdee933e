// Internal building blocks shared by the detectors.
#pragma once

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

// I-DT over the samples with usable[i] set; a window never spans a sample with barrier[i] set (a
// blink, a saccade) nor a run of unusable samples longer than o.max_gap_ms. Sets labels of the
// fixations found to kFixation and appends each fixation's first sample (and the sample after its
// last) to `starts`.
void IdtCore(const GazeAngles& a, const std::vector<char>& usable, const std::vector<char>& barrier,
             const IdtOptions& o, std::vector<SampleClass>* labels, std::vector<std::size_t>* starts);

}  // namespace regard::fixations::detail
