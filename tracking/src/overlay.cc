// WriteOverlayVideo: the scene video again, with what the track found drawn over it.
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "opencv_types.h"
#include "regard/tracking/track.h"
#include "video_io.h"

namespace regard::tracking {

namespace {

void DrawFrame(const TrackedFrame& t, const MarkerMap& map, const std::string& family,
               const CameraIntrinsics& camera, cv::Mat* bgr) {
  const cv::Scalar green(0, 200, 0), red(0, 0, 255), white(255, 255, 255);
  for (const MarkerSighting& s : t.sightings) {
    std::vector<cv::Point> outline;
    for (const Vec2d& c : s.corners)
      outline.emplace_back(static_cast<int>(c.x + 0.5), static_cast<int>(c.y + 0.5));
    cv::polylines(*bgr, outline, true, green, 1, cv::LINE_AA);
    cv::putText(*bgr, std::to_string(s.id), outline[0] + cv::Point(3, -4), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                green, 1, cv::LINE_AA);
  }
  if (t.pose.status == PoseStatus::kOk) {
    const Rigid3d camera_from_world = t.pose.world_from_camera.Inverse();
    for (const Marker& m : map.markers) {
      if (m.family != family) continue;
      for (const Vec3d& corner : m.corners) {
        const Vec3d q = camera_from_world * corner;
        if (!(q.z > 0.05)) continue;
        const Vec2d px = Project(camera, q);
        if (px.x < 0 || px.y < 0 || px.x > camera.width - 1 || px.y > camera.height - 1) continue;
        cv::drawMarker(*bgr, cv::Point(static_cast<int>(px.x + 0.5), static_cast<int>(px.y + 0.5)), red,
                       cv::MARKER_CROSS, 9, 1, cv::LINE_AA);
      }
    }
  }
  char line[160];
  std::snprintf(line, sizeof line, "frame %zu  %s  markers %d of %d seen  rms %.2f px%s", t.index,
                ToString(t.pose.status), t.pose.markers, t.seen, t.pose.rms_px,
                t.smoothed ? "  smoothed" : "");
  cv::putText(*bgr, line, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 3,
              cv::LINE_AA);
  cv::putText(*bgr, line, cv::Point(10, 24), cv::FONT_HERSHEY_SIMPLEX, 0.6, white, 1, cv::LINE_AA);
}

}  // namespace

Status WriteOverlayVideo(const SceneVideo& video, const std::vector<TrackedFrame>& frames,
                         const MarkerMap& map, const std::string& family, const CameraIntrinsics& camera,
                         const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(SceneVideoReader reader, SceneVideoReader::Open(video));
  const double fps = reader.frames_per_second() > 0 ? reader.frames_per_second() : 30;
  REGARD_ASSIGN_OR_RETURN(std::unique_ptr<internal::VideoSink> out,
                          internal::CreateVideo(path, fps, reader.width(), reader.height(), true));
  VideoFrame f;
  std::size_t i = 0;
  cv::Mat bgr;
  while (true) {
    REGARD_ASSIGN_OR_RETURN(const bool more, reader.Next(&f));
    if (!more) break;
    const cv::Mat gray(f.image.height, f.image.width, CV_8UC1, const_cast<std::uint8_t*>(f.image.pixels),
                       f.image.stride);
    cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
    while (i < frames.size() && frames[i].index < f.index) ++i;
    if (i < frames.size() && frames[i].index == f.index) DrawFrame(frames[i], map, family, camera, &bgr);
    out->Write(bgr);
  }
  out->Close();
  return OkStatus();
}

}  // namespace regard::tracking
