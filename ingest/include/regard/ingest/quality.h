// Data quality of one recording: the figures every eye-tracking paper is asked to report —
// duration, sample count, measured sampling rate, data loss per eye and binocular, timestamp
// anomalies, and precision (RMS sample-to-sample and STD, degrees) over stable stretches.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "regard/core/recording.h"
#include "regard/ingest/checks.h"

namespace regard::ingest {

struct QualityOptions {
  // Precision is measured in consecutive windows of this length (ms) in which every sample of the
  // eye is valid and no step is a loss (longer than 3 median steps and 1.5 × the 95th percentile
  // step). Default 200 ms.
  double window_ms = 200.0;
  // A window counts as stable (fixation-like) if no direction in it is farther than this from the
  // window's mean direction (degrees). Default 2°.
  double max_window_dispersion_deg = 2.0;
  // Windows with fewer samples than this are not used. Default 5.
  int min_window_samples = 5;
  TimestampCheckOptions timestamps;
};

struct EyeQuality {
  bool present = false;                     // the recording carries this signal with gaze (direction or 2D)
  std::int64_t valid = 0;                   // samples with a valid value
  double loss_share = 0;                    // 1 - valid / samples
  std::array<std::int64_t, 9> by_status{};  // count per SampleStatus
  // Precision over stable windows (median of the windows' values), degrees; NaN when the signal has
  // no directions (screen pixels without screen geometry) or no stable window was found.
  double precision_rms_s2s_deg = kNaN;
  double precision_std_deg = kNaN;
  std::int64_t precision_windows = 0;
};

struct QualityReport {
  std::int64_t samples = 0;
  double duration_s = 0;  // last minus first timestamp
  TimestampReport timestamps;
  std::array<EyeQuality, kNumEyes> eyes;  // left, right, combined
  // Share of samples in which neither the left nor the right eye is valid (NaN if the recording
  // carries fewer than two eyes).
  double binocular_loss_share = kNaN;
  std::int64_t head_poses = 0, imu_samples = 0, markers = 0;
  std::array<std::int64_t, kNumEventKinds> vendor_events{};  // per EventKind
};

QualityReport MeasureQuality(const Recording& recording, const QualityOptions& options = {});

// The report with the recording's description (file, format, device, rates, eyes, warnings) as
// JSON text (`regard inspect --json`); unknown numbers are null.
std::string QualityJson(const Recording& recording, const QualityReport& report, int indent = 2);

}  // namespace regard::ingest
