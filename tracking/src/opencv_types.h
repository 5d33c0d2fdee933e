// regard's camera types as OpenCV's (internal to tracking/: OpenCV's types stay inside src/).
#pragma once

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/tracking/camera.h"

namespace regard::tracking::internal {

inline cv::Matx33d CameraMatrix(const CameraIntrinsics& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }
// The radial-tangential coefficients (an empty vector where there are none).
inline std::vector<double> DistortionCoefficients(const CameraIntrinsics& c) {
  return c.model == LensModel::kRadialTangential ? c.distortion : std::vector<double>{};
}
inline cv::Vec4d FisheyeCoefficients(const CameraIntrinsics& c) {
  cv::Vec4d d(0, 0, 0, 0);
  for (std::size_t i = 0; i < 4 && i < c.distortion.size(); ++i) d[static_cast<int>(i)] = c.distortion[i];
  return d;
}

// The pixels of points in the frame that (rvec, tvec) takes into the camera's, through the
// camera's lens model.
inline std::vector<cv::Point2d> ProjectPoints(const CameraIntrinsics& c,
                                              const std::vector<cv::Point3d>& points, const cv::Vec3d& rvec,
                                              const cv::Vec3d& tvec) {
  std::vector<cv::Point2d> pixels;
  if (c.model == LensModel::kFisheye)
    cv::fisheye::projectPoints(points, pixels, rvec, tvec, CameraMatrix(c), FisheyeCoefficients(c));
  else
    cv::projectPoints(points, rvec, tvec, CameraMatrix(c), DistortionCoefficients(c), pixels);
  return pixels;
}

// The transform OpenCV's (rvec, tvec) stands for: target_from_source (camera_from_world for
// solvePnP's answer), as regard's Rigid3d.
inline Rigid3d FromRvecTvec(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  const glm::dmat3 m(r(0, 0), r(1, 0), r(2, 0), r(0, 1), r(1, 1), r(2, 1), r(0, 2), r(1, 2), r(2, 2));  // column-major
  return {glm::normalize(glm::quat_cast(m)), Vec3d(tvec[0], tvec[1], tvec[2])};
}

// Pixels as normalized, undistorted image coordinates (x/z, y/z of the ray), through the lens model.
inline std::vector<cv::Point2d> Normalized(const CameraIntrinsics& c,
                                           const std::vector<cv::Point2d>& pixels) {
  std::vector<cv::Point2d> out;
  if (pixels.empty()) return out;
  if (c.model == LensModel::kFisheye)
    cv::fisheye::undistortPoints(pixels, out, CameraMatrix(c), FisheyeCoefficients(c));
  else
    cv::undistortPoints(pixels, out, CameraMatrix(c), DistortionCoefficients(c));
  return out;
}

}  // namespace regard::tracking::internal
