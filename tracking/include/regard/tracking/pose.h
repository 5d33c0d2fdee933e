// The scene camera's pose in one frame from the markers it sees (a Perspective-n-Point problem over
// every visible marker's corners at once).
//
// One marker: its four coplanar corners (IPPE), whose two mirror-image solutions a single marker
// cannot always tell apart; where the second fits the corners almost as well (its reprojection RMS
// within `ambiguity_ratio` of the best), the frame is kAmbiguous and the caller (a smoother over the
// track) chooses. Two or more markers: SQPnP, refined by Levenberg–Marquardt on the reprojection
// error. A frame whose corners fit worse than `max_rms_px` is kRejected; frames without a marker of
// the map keep kNoMarkers, with no pose invented.
#pragma once

#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/tracking/camera.h"
#include "regard/tracking/marker_map.h"
#include "regard/tracking/markers.h"

namespace regard::tracking {

enum class PoseStatus : std::uint8_t {
  kOk,
  kNoMarkers,  // no marker of the map in view
  kAmbiguous,  // one marker, two poses that fit it about as well (world_from_camera: the better)
  kRejected,   // the corners fit no pose within max_rms_px
};
const char* ToString(PoseStatus s);

struct PoseOptions {
  double max_rms_px = 2.0;        // reprojection RMS above which a pose is rejected
  double ambiguity_ratio = 0.75;  // one marker: ambiguous where best RMS > ratio · second RMS
  std::string Check() const;      // "" or "field: rule"
};

struct FramePose {
  PoseStatus status = PoseStatus::kNoMarkers;
  // The camera in the world (OpenCV's camera frame: x right, y down, z forward; HeadFromCamera turns
  // it into regard's head frame). Identity where status is kNoMarkers.
  Rigid3d world_from_camera;
  // kAmbiguous: the other mirror-image pose (world_from_camera is the better fit).
  Rigid3d alternative;
  double rms_px = 0;  // the corners' reprojection RMS (pixels)
  int markers = 0;    // markers of the map used
};

// The pose from the sightings of `family`'s markers (those not in `map` are left out).
FramePose EstimatePose(const std::vector<MarkerSighting>& sightings, const std::string& family,
                       const MarkerMap& map, const CameraIntrinsics& camera, const PoseOptions& options = {});

}  // namespace regard::tracking
