// Planted truth for tracking/'s tests: a room's markers as a camera with known intrinsics sees them
// from a known pose, rendered as an 8-bit grey frame (internal to tracking/'s tests).
#pragma once

#include <vector>

#include "regard/scene/shapes.h"
#include "regard/tracking/camera.h"
#include "regard/tracking/marker_map.h"
#include "regard/tracking/markers.h"
#include "regard/tracking/synth.h"

namespace regard::tracking::test_frames {

// A 1280 × 720 camera with a 900-pixel focal length (about 71° across), no distortion.
inline CameraIntrinsics Hd720() {
  CameraIntrinsics c;
  c.width = 1280, c.height = 720;
  c.fx = c.fy = 900;
  c.cx = 639.5, c.cy = 359.5;
  return c;
}

// A room with printed apriltag36h11 markers of `side` metres: ids 0–5 on the far wall (z = −3.5,
// facing +Z, at x −0.8, 0, 0.8 and heights 1.3 and 1.9 m), ids 6 and 7 on the left wall (x = −1.5,
// facing +X, at z −2 and −1, 1.6 m high).
inline scene::Scene MarkerRoom(double side = 0.15) {
  scene::Scene s;
  int id = 0;
  for (double y : {1.3, 1.9})
    for (double x : {-0.8, 0.0, 0.8})
      scene::AddNode(&s, scene::Rectangle(side, side), "marker_apriltag36h11_" + std::to_string(id++),
                     Vec3d(x, y, -3.5));
  for (double z : {-2.0, -1.0}) {
    const int n = scene::AddNode(&s, scene::Rectangle(side, side),
                                 "marker_apriltag36h11_" + std::to_string(id++), Vec3d(-1.5, 1.6, z));
    s.nodes[static_cast<std::size_t>(n)].rotation = glm::angleAxis(kPi / 2, Vec3d(0, 1, 0));  // +Z to +X
  }
  return s;
}

// MarkerRoom with more markers, for walks that turn: ids 8 and 9 on the right wall (x = 1.5, facing
// −X, at z −2 and −1, 1.6 m high) and ids 10 and 11 on a table's front (z = −2, facing +Z, at x −0.4
// and 0.4, 0.75 m high). Looking back (toward +Z) no marker is in view.
inline scene::Scene MarkerRoomAround(double side = 0.15) {
  scene::Scene s = MarkerRoom(side);
  int id = 8;
  for (double z : {-2.0, -1.0}) {
    const int n = scene::AddNode(&s, scene::Rectangle(side, side),
                                 "marker_apriltag36h11_" + std::to_string(id++), Vec3d(1.5, 1.6, z));
    s.nodes[static_cast<std::size_t>(n)].rotation = glm::angleAxis(-kPi / 2, Vec3d(0, 1, 0));  // +Z to −X
  }
  for (double x : {-0.4, 0.4})
    scene::AddNode(&s, scene::Rectangle(side, side), "marker_apriltag36h11_" + std::to_string(id++),
                   Vec3d(x, 0.75, -2.0));
  return s;
}

// world_from_camera (OpenCV's camera frame) for a head at `position` turned by `yaw_deg` (to the
// left, about +Y) and `pitch_deg` (up), looking along the head's −Z.
inline Rigid3d CameraAt(const Vec3d& position, double yaw_deg, double pitch_deg) {
  const Quatd r =
      glm::angleAxis(DegToRad(yaw_deg), Vec3d(0, 1, 0)) * glm::angleAxis(DegToRad(pitch_deg), Vec3d(1, 0, 0));
  return Rigid3d{r, position} * HeadFromCamera();
}

// The frame the camera sees (synth.h).
inline std::vector<std::uint8_t> Render(const MarkerMap& map, const CameraIntrinsics& camera,
                                        const Rigid3d& world_from_camera) {
  return RenderMarkers(map, camera, world_from_camera);
}

inline GrayImage View(const std::vector<std::uint8_t>& pixels, const CameraIntrinsics& c) {
  return GrayImage{c.width, c.height, static_cast<std::size_t>(c.width), pixels.data()};
}

}  // namespace regard::tracking::test_frames
