// A viewing event: what heat maps and statistics consume — the paper's tuple (head pose, both eye
// positions and directions, duration) plus where it came from and, once gaze/ has run, where in the
// scene it landed. Nothing downstream knows whether a fixation detector or one raw sample (dwell
// mode) made it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>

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

// The values of ViewingEvent::por_status that gaze/ writes (events.tsv's por_status column, read
// back as written) and other layers test for; a vergence estimate that failed gives its own reason
// instead ("parallel", "divergent", ...: gaze/vergence.h).
namespace por_status {
inline constexpr const char kRaycast[] = "raycast";     // the gaze ray's first hit
inline constexpr const char kHybrid[] = "hybrid";       // the hit, its depth checked by vergence
inline constexpr const char kVergence[] = "vergence";   // where the eyes' rays meet, no scene
inline constexpr const char kNoHit[] = "no hit";        // the ray met nothing (within range)
inline constexpr const char kBackFace[] = "back face";  // it met the back of a one-sided surface
inline constexpr const char kNoHeadPose[] = "no head pose";
inline constexpr const char kNoGazeRay[] = "no gaze ray";
inline constexpr const char kNeedsBothEyes[] = "needs both eyes";  // vergence asked, one eye known
}  // namespace por_status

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
  // (por_status above).
  std::optional<Vec3d> point_of_regard;
  std::string object;
  Vec2d uv{kNaN};
  Vec3d local_point{kNaN};
  double depth_m = kNaN;
  double depth_sigma_m = kNaN;
  std::string por_status;

  // The trial the event starts in and its condition (core/segments.h); "" outside every trial, or
  // where the recording was not divided into trials.
  std::string trial, condition;

  double duration_s() const { return ToSeconds(duration); }
};

}  // namespace regard
