// Synthetic recordings with planted truth, and writers of vendor formats — for the bundled demo,
// for round-trip tests of the readers, and for benchmarks.
//
// The simulated wearer alternates fixations on random targets with main-sequence saccades between them,
// blinks at a fixed interval, and has white angular noise on each eye: with per-axis noise σ, the planted
// precision is STD = σ·√2 and RMS sample-to-sample = 2σ (radial), which MeasureQuality must find.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "regard/core/recording.h"
#include "regard/core/status.h"

namespace regard::ingest {

struct SimulationOptions {
  double duration_s = 20.0;  // recording length
  double rate_hz = 100.0;    // sampling rate (Tobii Glasses 3: 100 Hz)
  double noise_deg = 0.05;   // per-axis white noise σ on each eye's direction, degrees
  double fixation_min_ms = 180.0, fixation_max_ms = 450.0;  // uniform fixation durations
  // Saccade duration: 0 (default) follows the main sequence, D = 2.2 ms/° × amplitude + 21 ms
  // (Carpenter 1988), with a smooth (1 - cos) velocity profile peaking at π/2 × the mean velocity;
  // > 0 gives every saccade this duration.
  double saccade_ms = 0.0;
  double target_range_deg = 15.0;  // targets uniform in ±range azimuth and elevation
  double target_distance_m = 1.0;  // vergence distance of every target
  double blink_every_s = 4.0;      // one blink per interval (0: none)
  double blink_ms = 150.0;
  double ipd_m = 0.063;  // eyes at (∓ipd/2, 0, 0) in the head frame (left at -x)
  std::uint32_t seed = 1;

  std::string Check() const;  // "" or "field: rule"
};

// A planted fixation; a blink inside a fixation splits it in two (no event straddles a blink).
struct PlantedFixation {
  Timestamp start = 0, end = 0;  // first and last sample inside the fixation
  Vec3d direction{0.0};          // cyclopean direction to the target, head frame
};

struct Simulation {
  // The truth: eyes valid outside blinks, kBlink inside; point_of_regard is the vergence point of
  // the two noisy rays (as a vendor computes it), not the planted target.
  Recording recording;
  std::vector<PlantedFixation> fixations;
  std::int64_t blink_samples = 0;
};

Simulation Simulate(const SimulationOptions& options);

// Writes `recording` as a Tobii Pro Glasses 3 gazedata file (gzip NDJSON, timestamps in seconds
// from the first sample); samples without a valid eye are written with empty data, as the glasses do.
Status WriteTobiiG3(const Recording& recording, const std::filesystem::path& path);

// Writes `recording` as a Pupil Player gaze_positions.csv with the 3D columns (binocular rows;
// invalid samples with confidence 0).
Status WritePupilCoreCsv(const Recording& recording, const std::filesystem::path& path);

}  // namespace regard::ingest
