#include "regard/tracking/synth.h"

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "regard/tracking/markers.h"
#include "video_io.h"

namespace regard::tracking {

std::vector<std::uint8_t> RenderMarkers(const MarkerMap& map, const CameraIntrinsics& camera,
                                        const Rigid3d& world_from_camera) {
  constexpr int kSuper = 4, kMarkerPx = 10 * 8;  // 10 px a cell for the 8 cells of a 36h11 marker
  // The supersampled picture, kept from one frame to the next (each thread its own): 15 MB at 720p
  // that would otherwise be fresh memory, page by page, for every frame.
  thread_local cv::Mat big;
  big.create(camera.height * kSuper, camera.width * kSuper, CV_8UC1);
  big.setTo(cv::Scalar(150));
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
  thread_local cv::Mat frame;
  cv::resize(big, frame, cv::Size(camera.width, camera.height), 0, 0, cv::INTER_AREA);
  return std::vector<std::uint8_t>(frame.datastart, frame.dataend);
}

Status WriteMarkerVideo(const std::string& path, const MarkerMap& map, const CameraIntrinsics& camera,
                        const std::vector<Rigid3d>& world_from_camera, double fps) {
  REGARD_ASSIGN_OR_RETURN(std::unique_ptr<internal::VideoSink> out,
                          internal::CreateVideo(path, fps, camera.width, camera.height, false));
  for (const Rigid3d& pose : world_from_camera) {
    std::vector<std::uint8_t> frame = RenderMarkers(map, camera, pose);
    out->Write(cv::Mat(camera.height, camera.width, CV_8UC1, frame.data()));
  }
  out->Close();
  return OkStatus();
}

}  // namespace regard::tracking
