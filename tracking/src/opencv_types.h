// regard's camera types as OpenCV's (internal to tracking/: OpenCV's types stay inside src/).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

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

}  // namespace regard::tracking::internal
