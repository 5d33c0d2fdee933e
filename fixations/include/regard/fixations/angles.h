// Angular gaze, one entry per recording sample, in the frame a detector should classify in:
// eye-in-head, or the world frame where the head pose is known (then the default: a head turn with
// a steady world gaze — the vestibulo-ocular reflex — stays one fixation).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "regard/core/recording.h"
#include "regard/core/status.h"
#include "regard/core/viewing_event.h"

namespace regard::fixations {

enum class EyeChoice {
  kMean,  // mean direction of the valid eyes (one eye where the other is invalid); default
  kLeft,
  kRight,
  kCombined,  // the vendor's combined signal
};

struct AngleOptions {
  // Which signal. kMean falls back to the combined signal when the recording has no per-eye
  // directions (Pupil Invisible, Pico, monocular screen data read as combined).
  EyeChoice eyes = EyeChoice::kMean;
  // The frame; unset: world when the recording has head poses, else head.
  std::optional<GazeFrame> frame;
  // Samples inside the vendor's blink events (Pupil's blinks.csv, EyeLink's EBLINK, Pupil Cloud)
  // become blinks, whatever their own status says. Default on.
  bool vendor_blinks = true;
  std::string Check() const { return ""; }
};

struct GazeAngles {
  GazeFrame frame = GazeFrame::kHead;
  std::vector<Timestamp> time;
  std::vector<Vec3f> direction;      // unit, in `frame`; NaN where status is not kValid
  std::vector<SampleStatus> status;  // kValid, kBlink (any chosen eye in a blink or closed), else why
  Duration sample_period = 0;        // median step between samples
  std::size_t size() const { return time.size(); }
  bool valid(std::size_t i) const { return status[i] == SampleStatus::kValid; }
};

// Errors: no signal with directions (screen pixels without the screen geometry), the chosen eye
// absent, or the world frame asked for without head poses.
Result<GazeAngles> ComputeGazeAngles(const Recording& recording, const AngleOptions& options = {});

// SortedHeadPoses and HeadPoseAt live in core (regard/core/recording.h).
using regard::HeadPoseAt;
using regard::SortedHeadPoses;

}  // namespace regard::fixations
