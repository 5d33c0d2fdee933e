// Planted truth for marker tracking: the frame a camera with known intrinsics sees of a marker map
// from a known pose — for tests, benchmarks and for checking a marker layout before printing it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/status.h"
#include "regard/tracking/camera.h"
#include "regard/tracking/marker_map.h"

namespace regard::tracking {

// An 8-bit grey frame (row-major, `camera.width` bytes a row) of a wall of grey 150 with each marker
// of the map printed on white paper (a margin of a quarter of its side: two cells of an
// apriltag36h11) at its corners, seen from
// world_from_camera (OpenCV's camera frame) through the camera's lens; rendered at 4 × 4 samples a
// pixel and averaged, so that edges are antialiased as a real lens leaves them. Markers not wholly
// in front of the camera are left out; the wall is everywhere else (no occlusion, no lighting).
// Each calling thread keeps its 4 × 4 working picture (16 bytes a pixel of the camera) for the next.
std::vector<std::uint8_t> RenderMarkers(const MarkerMap& map, const CameraIntrinsics& camera,
                                        const Rigid3d& world_from_camera);

// RenderMarkers from each pose in turn, written as a video of `fps` frames a second; the file's
// extension picks the codec: .mkv lossless FFV1, .mp4 MPEG-4 part 2, .avi Motion JPEG. Errors: any
// other extension, or a file FFmpeg cannot write (naming it).
Status WriteMarkerVideo(const std::string& path, const MarkerMap& map, const CameraIntrinsics& camera,
                        const std::vector<Rigid3d>& world_from_camera, double fps);

}  // namespace regard::tracking
