// A marker map built from the scene video itself: the markers whose place in the room nobody
// measured, found from the frames that see them together with markers of known place — a bundle
// adjustment (Ceres) of the camera's poses and the new markers' poses, anchored to three or more
// known markers (Pupil's head pose tracker builds its marker model so, in a frame of its own; here
// it is the scene's frame, so the result is a marker map like any other).
//
// Walk the room once filming slowly, the known markers in view at the start and end and the new
// ones seen each from several places; a new marker is placed from the frames where the camera's
// pose is known from placed markers (those known, then those placed from them), and all are
// adjusted together.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/tracking/camera.h"
#include "regard/tracking/marker_map.h"
#include "regard/tracking/markers.h"
#include "regard/tracking/scene_video.h"

namespace regard::tracking {

struct MapBuildOptions {
  std::string family = "apriltag36h11";
  double side_m = 0.15;          // the printed side of the markers not in the known map (metres)
  std::size_t min_frames = 5;    // a new marker seen in fewer frames with a posed camera is left out
  std::size_t max_frames = 400;  // frames in the adjustment, spread over those that see a new marker
  double corner_sigma_px = 0.3;  // a corner's detection noise; Huber beyond 3 sigmas
  DetectOptions detect;
  std::string Check() const;  // "" or "field: rule"
};

struct MapBuildStats {
  std::size_t frames = 0;           // frames read
  std::size_t adjusted_frames = 0;  // camera poses in the adjustment
  std::size_t known_seen = 0;       // known markers seen in the video
  std::vector<int> placed;          // ids of the new markers placed
  std::vector<int> left_out;        // ids seen, but in too few frames with a posed camera
  double rms_px = 0;                // the adjusted corners' reprojection RMS
};

// The known markers and the new ones placed (their corners from the adjusted pose, side `side_m`).
// Errors: fewer than three known markers seen in the video, or the video's own.
Result<MarkerMap> BuildMarkerMap(SceneVideoReader& video, const MarkerMap& known,
                                 const CameraIntrinsics& camera, const MapBuildOptions& options = {},
                                 MapBuildStats* stats = nullptr);

// The map as a marker map file (ReadMarkerMap reads it back): each marker by its four corners.
std::string MarkerMapYaml(const MarkerMap& map);

}  // namespace regard::tracking
