// Calibration with Ceres: given targets at known 3D positions and the time spans a participant
// looked at them, fit per-eye corrections to the tracker's eye-in-head rays —
//  - a rotation offset per eye (angle-axis, head frame; what a slipped headset or a poor vendor
//    calibration leaves),
//  - optionally an eye-position offset per eye (metres, with a Gaussian prior), and
//  - optionally a depth correction of the vergence depth (1/Z' = α/Z + β, fitted in inverse depth,
//    i.e. in the vergence-angle domain), which needs targets at three or more depths —
// with a robust loss, and reports residuals on held-out validation targets.
//
// Terms the targets cannot identify are frozen with a message, never fitted into nonsense: eye
// positions need targets at two or more depths (parallax), the depth correction three, and a
// rotation's roll about the line of sight needs targets in more than one direction.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/recording.h"
#include "regard/core/status.h"
#include "regard/core/viewing_event.h"

namespace regard::gaze {

struct CalibrationTarget {
  std::string name;
  Vec3d position{kNaN};          // world frame, metres (head frame if the recording has no head pose)
  Timestamp start = 0, end = 0;  // the span the participant looked at it, on the recording's clock
  bool held_out = false;         // a validation target: not fitted, its residual reported
};

// The frame the targets' positions are given in.
enum class TargetsFrame : std::uint8_t {
  kAuto,   // the world where the recording has head poses, else the head
  kHead,   // the head (x right, y up, −z forward, metres from the eyes' middle); head poses unused
  kWorld,  // the world: the recording must have head poses, or the fit is refused
};

struct CalibrationOptions {
  // A target taken in the head frame (kHead, or kAuto without head poses) must lie in front of the
  // eyes — at least 5 cm away and at most 60° from straight ahead, as calibration targets do —
  // or the fit is refused: a world-frame position read as a head-frame one (a target 1.6 m up and
  // 2 m behind) fits a "calibration" of 10° and more without a word otherwise.
  TargetsFrame targets_frame = TargetsFrame::kAuto;
  bool fit_rotations = true;
  bool fit_positions = false;
  double position_prior_m = 0.005;  // σ of the prior pulling position offsets to zero
  bool fit_depth = false;
  double robust_loss_deg = 1.0;  // Huber loss scale on the angular residual
  double skip_ms = 0.0;          // samples this long after a span's start are left out (saccade latency)
  int max_iterations = 100;
  std::string Check() const;
};

// A correction of one eye's head-frame ray: direction' = R(rotation) · direction,
// origin' = origin + position_offset_m.
struct EyeCorrection {
  Vec3d rotation{0.0};  // angle-axis, radians
  Vec3d position_offset_m{0.0};
};

struct Calibration {
  std::array<EyeCorrection, 2> eyes;           // left, right
  double depth_alpha = 1.0, depth_beta = 0.0;  // 1/Z' = α/Z + β (identity by default)
  bool has_depth_correction = false;

  // The corrected vergence depth for a raw one (metres); NaN when the correction leaves it undefined.
  double CorrectDepth(double depth_m) const;
};

// Applies the correction to every sample's head-frame eye origins and directions, in place.
void ApplyCalibration(const Calibration& calibration, Recording* recording);
// The same for viewing events (their mean eye origins and directions).
void ApplyCalibration(const Calibration& calibration, std::vector<ViewingEvent>* events);

struct TargetResidual {
  std::string name;
  bool held_out = false;
  std::size_t samples = 0;                     // samples used (both eyes valid where available)
  std::array<double, 2> mean_deg{kNaN, kNaN};  // mean angle of the corrected rays from the target, per eye
  std::array<double, 2> rms_deg{kNaN, kNaN};
  double depth_error_m = kNaN;  // median vergence depth minus the true depth (after correction)
};

struct CalibrationSummary {
  std::vector<std::string> fitted;  // what was fitted
  std::vector<std::string> frozen;  // what was held fixed, each with the reason
  // What makes the fit suspect, for a person to read: a fit RMS over kSuspectFitRmsDeg (a
  // tracker's error after calibration is 0.5–2°; more says the targets' frame or spans are wrong).
  std::vector<std::string> warnings;
  static constexpr double kSuspectFitRmsDeg = 3.0;
  std::vector<TargetResidual> targets;
  double fit_rms_deg = kNaN;        // over the fitted targets' samples, both eyes
  double held_out_rms_deg = kNaN;   // over the held-out targets' samples
  double held_out_mean_deg = kNaN;  // accuracy on the held-out targets (mean angle)
  int iterations = 0;
  bool converged = false;
  std::string ceres_report;  // Ceres' BriefReport()

  std::string BriefReport() const;
};

struct CalibrationResult {
  Calibration calibration;
  CalibrationSummary summary;
};

// Errors: no fitted target, a target span without valid samples, a target position that is not
// finite, options that break their rules.
Result<CalibrationResult> FitCalibration(const Recording& recording,
                                         const std::vector<CalibrationTarget>& targets,
                                         const CalibrationOptions& options = {});

// Calibration files (JSON): {"left": {"rotation_deg": [x, y, z], "position_offset_m": [x, y, z]},
// "right": {...}, "depth": {"alpha": a, "beta": b}} — rotation_deg is the angle-axis vector in degrees.
Status WriteCalibration(const Calibration& calibration, const std::string& path);
Result<Calibration> ReadCalibration(const std::string& path);

// Targets files (CSV with a header): name,x,y,z,start_s,end_s[,held_out] — times in seconds from
// the recording's first sample, held_out 0 or 1.
Result<std::vector<CalibrationTarget>> ReadCalibrationTargets(const std::string& path,
                                                              Timestamp recording_start);

}  // namespace regard::gaze
