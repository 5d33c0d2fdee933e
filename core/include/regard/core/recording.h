// The canonical recording: what every reader in ingest/ produces, whatever the vendor.
//
// Conventions (all readers convert to these once, on ingest, and note it in RecordingInfo):
//  - time: int64 ns on the recording's clock (RecordingInfo::clock names it);
//  - gaze rays: per eye, origin (m) and unit direction in the head frame (see geometry.h:
//    +X right, +Y up, -Z forward);
//  - 2D gaze: on the tracker's image plane (RecordingInfo::plane says which: screen pixels with the
//    origin top-left and +y down, or the scene camera's image normalized to [0,1], origin top-left);
//  - missing values are NaN, never 0 or a vendor sentinel; an eye's `status` says why it is invalid.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/samples.h"
#include "regard/core/time.h"

namespace regard {

// The wearer's head pose at one instant.
struct PoseSample {
  Timestamp time = 0;
  Rigid3d world_from_head;
};

// Inertial measurements of a wearable, in RecordingInfo::imu_frame.
struct ImuSample {
  Timestamp time = 0;
  Vec3f gyro = kNaN3f;               // angular velocity, rad/s
  Vec3f accel = kNaN3f;              // acceleration, m/s² (gravity included)
  std::optional<Quatd> orientation;  // vendor's fused orientation where given
};

// A message, a trial boundary or another vendor-logged happening.
struct Marker {
  Timestamp time = 0;
  std::string kind;  // "message", "block_start", "block_end", "sync_in", "sync_out", "input", ...
  std::string text;  // the vendor's text, unchanged
};

// Events the vendor's own software detected (EyeLink's online parser, Pupil Player, Pupil Cloud),
// kept as the vendor reported them, so regard's detectors can be compared with them.
// kPso: a post-saccadic oscillation (glissade), the wobble of the eye at the end of a saccade.
enum class EventKind : std::uint8_t { kFixation, kSaccade, kBlink, kPursuit, kPso };
inline constexpr int kNumEventKinds = 5;
const char* ToString(EventKind kind);
// Whether the viewer takes in what is looked at during such an event: fixations and smooth
// pursuits (and dwell samples, which are fixations), not saccades, their oscillations or blinks.
inline bool IsLook(EventKind kind) { return kind == EventKind::kFixation || kind == EventKind::kPursuit; }

struct VendorEvent {
  EventKind kind = EventKind::kFixation;
  Eye eye = Eye::kCombined;  // kCombined where the vendor does not split events by eye
  Timestamp start = 0;       // time of the first sample in the event
  Timestamp end = 0;         // time of the last sample (EyeLink) or the event's end (others), as reported
  double duration_ms =
      kNaN;              // the duration the vendor reports (EyeLink counts one sample more than end-start)
  Vec2d position{kNaN};  // fixations: mean 2D gaze; saccades: start (RecordingInfo::plane units)
  Vec2d end_position{kNaN};           // saccades: end position
  double amplitude_deg = kNaN;        // saccades
  double peak_velocity_deg_s = kNaN;  // saccades
  double pupil = kNaN;                // fixations: mean pupil size
  double dispersion_deg = kNaN;       // fixations (Pupil)
  Vec3d point_of_regard{kNaN};        // fixations: 3D point in the head frame, metres (Pupil)
  std::int64_t vendor_id = -1;        // the vendor's event id where it has one
};

// A per-sample categorical channel: human coders' labels, a vendor's looked-at object name, ...
struct SampleLabels {
  std::string name;                     // e.g. "label" (coder), "NameOfLookedObject" (Pico)
  std::vector<std::string> dictionary;  // value of each code; code 0 is "" (no label)
  std::vector<std::uint32_t> codes;     // one code per sample in Recording::samples
};

// The physical screen of a screen-based tracker, for pixels -> degrees.
struct ScreenGeometry {
  double width_m = 0, height_m = 0;  // visible area
  int width_px = 0, height_px = 0;
  double distance_m = 0;  // eye to screen centre, along the screen normal
  bool valid() const {
    return width_m > 0 && height_m > 0 && width_px > 0 && height_px > 0 && distance_m > 0;
  }
};

enum class PlaneKind : std::uint8_t {
  kNone,                  // no 2D gaze
  kScreenPixels,          // screen pixels, origin top-left, +y down
  kSceneImageNormalized,  // scene camera image, [0,1]², origin top-left, +y down
  kSceneImagePixels,      // scene camera image in pixels, origin top-left, +y down
  kDegrees,  // visual angle in degrees from straight ahead: x azimuth (+ right), y elevation (+ up)
};
const char* ToString(PlaneKind kind);

struct RecordingInfo {
  std::string format;              // reader that produced it, e.g. "eyelink-asc"
  std::string device;              // what the file says about the device
  std::string source_file;         // the file read
  std::string clock;               // what the timestamps count, e.g. "EyeLink tracker clock"
  double declared_rate_hz = kNaN;  // the rate the file declares (NaN if none)
  std::string pupil_unit;          // "mm", "area (arbitrary units)", ...
  PlaneKind plane = PlaneKind::kNone;
  // The screen of a screen-based tracker: physical, or an equivalent one at a nominal 1 m derived
  // from the tracker's angular resolution (the conversions say which); only the ratios matter.
  std::optional<ScreenGeometry> screen;
  std::string head_frame;                // where the head frame's origin is for this device
  std::string imu_frame;                 // axes of ImuSample (empty if no IMU)
  std::vector<std::string> conversions;  // what the reader converted (frames, units, codings)
  std::vector<std::string> warnings;     // findings of the ingest checks, for a person to read
};

struct Recording {
  RecordingInfo info;
  GazeSamples samples;                 // in file order (sorted only if the repair policy asked for it)
  std::vector<PoseSample> head_poses;  // world_from_head over time, where the file has it
  std::vector<ImuSample> imu;
  std::vector<Marker> markers;
  std::vector<VendorEvent> events;
  std::vector<SampleLabels> labels;  // each with one code per sample
};

// Direction in the head frame for a screen position, with the eye on the screen's normal through
// its centre (the usual assumption of screen-based trackers): +X right, +Y up, -Z toward the screen.
Vec3f ScreenPixelToDirection(const ScreenGeometry& screen, Vec2f pixel);

// Unit direction in the head frame for an azimuth (+ toward the wearer's right) and an elevation
// (+ up), in degrees: (sin a cos e, sin e, -cos a cos e).
Vec3f AzimuthElevationToDirection(double azimuth_deg, double elevation_deg);

// The recording's head poses sorted by time (readers keep file order).
std::vector<PoseSample> SortedHeadPoses(const Recording& recording);

// world_from_head at time t, interpolated (slerp) between the two nearest poses of a track sorted by
// time; nullopt outside the track or across a step longer than max_gap.
std::optional<Rigid3d> HeadPoseAt(const std::vector<PoseSample>& poses, Timestamp t,
                                  Duration max_gap = 200 * kNanosecondsPerMillisecond);

}  // namespace regard
