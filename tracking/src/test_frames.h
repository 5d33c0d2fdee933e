// Planted truth for tracking/'s tests: a room's markers as a camera with known intrinsics sees them
// from a known pose, rendered as an 8-bit grey frame (internal to tracking/'s tests).
#pragma once

#include <opencv2/imgproc.hpp>
#include <vector>

#include "regard/scene/shapes.h"
#include "regard/tracking/camera.h"
#include "regard/tracking/marker_map.h"
#include "regard/tracking/markers.h"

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

// The frame the camera sees: a wall of grey 150, each marker of the map (with a white margin of two
// cells) mapped onto its projected corners, rendered at 4 × 4 samples a pixel and averaged, so that
// edges are antialiased as a real lens leaves them. Markers behind the camera are left out.
inline std::vector<std::uint8_t> Render(const MarkerMap& map, const CameraIntrinsics& camera,
                                        const Rigid3d& world_from_camera) {
  constexpr int kSuper = 4, kMarkerPx = 10 * 8;  // 10 px a cell for the 8 cells of a 36h11 marker
  cv::Mat big(camera.height * kSuper, camera.width * kSuper, CV_8UC1, cv::Scalar(150));
  CameraIntrinsics hi = camera;
  hi.width *= kSuper, hi.height *= kSuper;
  hi.fx *= kSuper, hi.fy *= kSuper;
  hi.cx = kSuper * camera.cx + 0.5 * (kSuper - 1), hi.cy = kSuper * camera.cy + 0.5 * (kSuper - 1);
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  for (const Marker& m : map.markers) {
    auto drawn = DrawMarker(m.family, m.id, kMarkerPx);
    if (!drawn.ok()) continue;
    constexpr int kMargin = 2 * kMarkerPx / 8;
    cv::Mat printed(kMarkerPx + 2 * kMargin, kMarkerPx + 2 * kMargin, CV_8UC1, cv::Scalar(255));
    cv::Mat(kMarkerPx, kMarkerPx, CV_8UC1, drawn->data())
        .copyTo(printed(cv::Rect(kMargin, kMargin, kMarkerPx, kMarkerPx)));
    // The printed sheet's corners (the margin's outer edge) in the world, and in the frame.
    const double grow = static_cast<double>(kMarkerPx + 2 * kMargin) / kMarkerPx;
    const Vec3d centre = 0.25 * (m.corners[0] + m.corners[1] + m.corners[2] + m.corners[3]);
    std::vector<cv::Point2f> src, dst;
    const float edge = static_cast<float>(printed.cols) - 0.5f;
    const cv::Point2f sheet[4] = {{-0.5f, -0.5f}, {edge, -0.5f}, {edge, edge}, {-0.5f, edge}};
    bool in_front = true;
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec3d c = camera_from_world * (centre + grow * (m.corners[k] - centre));
      in_front = in_front && c.z > 0.05;
      const Vec2d px = Project(hi, c);
      src.push_back(sheet[k]);
      dst.emplace_back(static_cast<float>(px.x), static_cast<float>(px.y));
    }
    if (!in_front) continue;
    // Into the sheet's bounding box only (the whole frame for each marker costs 50 times more).
    const cv::Rect box = cv::boundingRect(dst) & cv::Rect(0, 0, big.cols, big.rows);
    if (box.empty()) continue;
    for (cv::Point2f& d : dst) d -= cv::Point2f(static_cast<float>(box.x), static_cast<float>(box.y));
    cv::Mat roi = big(box);
    cv::warpPerspective(printed, roi, cv::getPerspectiveTransform(src, dst), roi.size(), cv::INTER_LINEAR,
                        cv::BORDER_TRANSPARENT);
  }
  cv::Mat frame;
  cv::resize(big, frame, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  return std::vector<std::uint8_t>(frame.datastart, frame.dataend);
}

inline GrayImage View(const std::vector<std::uint8_t>& pixels, const CameraIntrinsics& c) {
  return GrayImage{c.width, c.height, static_cast<std::size_t>(c.width), pixels.data()};
}

}  // namespace regard::tracking::test_frames
