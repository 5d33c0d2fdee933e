// A viewing event: what heat maps and statistics consume — the paper's tuple (head pose, both eye
// positions and directions, duration) plus where it came from and, once gaze/ has run, where in the
// scene it landed. Nothing downstream knows whether a fixation detector or one raw sample (dwell
// mode) made it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "regard/core/geometry.h"
#include "regard/core/recording.h"
#include "regard/core/time.h"

namespace regard {

// The frame gaze directions are expressed in.
enum class GazeFrame : std::uint8_t {
  kHead,   // eye-in-head (or, for screen trackers, relative to the screen-facing head)
  kWorld,  // the world frame, through the head pose
};
const char* ToString(GazeFrame frame);

// How an event's point of regard was found, or why it was not: set by gaze/, tested by the layers
// after it, written in events.tsv's por_status column by name and read back by name.
enum class PorStatus : std::uint8_t {
  kNone,           // not located (gaze/ has not run): "" (events.tsv: n/a)
  kRaycast,        // "raycast": the gaze ray's first hit
  kHybrid,         // "hybrid": the hit, its depth checked by vergence
  kVergence,       // "vergence": where the eyes' rays meet, no scene
  kNoHit,          // "no hit": the ray met nothing (within range)
  kBackFace,       // "back face": it met the back of a one-sided surface
  kNoHeadPose,     // "no head pose"
  kNoGazeRay,      // "no gaze ray"
  kNeedsBothEyes,  // "needs both eyes": vergence asked, one eye known
  // A vergence estimate that failed, by its reason (gaze/vergence.h's DepthStatus):
  kInvalid,    // "invalid": an eye's origin or direction is missing
  kParallel,   // "parallel": the rays' vergence angle is too small
  kDivergent,  // "divergent": they meet behind the eyes
  kBehind,     // "behind": they meet behind one eye only
  kTooFar,     // "too far": beyond the largest depth
};
// The status's name ("" for kNone), and the status of a name (false for a name that is none).
const char* ToString(PorStatus s);
bool ParsePorStatus(std::string_view name, PorStatus* out);
// Every name ParsePorStatus takes, comma-separated (for an error message).
std::string PorStatusNames();

struct ViewingEvent {
  EventKind type = EventKind::kFixation;
  Timestamp start = 0;                             // time of the first sample
  Duration duration = 0;                           // last minus first sample time plus one sample period
  std::int64_t first_sample = 0, last_sample = 0;  // indices into Recording::samples, inclusive
  GazeFrame frame = GazeFrame::kHead;
  Vec3d direction{kNaN};         // mean gaze direction (unit) in `frame`; NaN for blinks
  double dispersion_deg = kNaN;  // largest angle of a member sample from the mean direction

  // The paper's tuple, averaged over the event's valid samples (NaN where unknown):
  std::optional<Rigid3d> world_from_head;                        // head pose at the event's middle, if known
  std::array<Vec3d, 2> eye_origin{Vec3d(kNaN), Vec3d(kNaN)};     // left, right; head frame, metres
  std::array<Vec3d, 2> eye_direction{Vec3d(kNaN), Vec3d(kNaN)};  // left, right; head frame, unit

  // Filled by gaze/: the 3D point of regard (world, metres), the scene object (node name) it lands
  // on, where on the object (texture coordinates, and the point in the object's own frame), the
  // depth from the eyes' midpoint with its uncertainty (vergence), and how it was found or why not
  // (PorStatus above).
  std::optional<Vec3d> point_of_regard;
  std::string object;
  Vec2d uv{kNaN};
  Vec3d local_point{kNaN};
  double depth_m = kNaN;
  double depth_sigma_m = kNaN;
  PorStatus por_status = PorStatus::kNone;

  // The trial the event starts in and its condition (core/segments.h); "" outside every trial, or
  // where the recording was not divided into trials.
  std::string trial, condition;

  double duration_s() const { return ToSeconds(duration); }
};

}  // namespace regard
