#include "regard/tracking/camera.h"

#include <cmath>

#include "opencv_types.h"

namespace regard::tracking {

const char* ToString(LensModel m) { return m == LensModel::kFisheye ? "fisheye" : "radial-tangential"; }

std::string CameraIntrinsics::Check() const {
  if (width <= 0 || height <= 0) return "width, height: must be > 0 (the image's pixels)";
  if (!(fx > 0) || !(fy > 0)) return "fx, fy: must be > 0 (focal lengths in pixels)";
  if (!std::isfinite(cx) || !std::isfinite(cy))
    return "cx, cy: must be finite (the principal point in pixels)";
  for (double d : distortion)
    if (!std::isfinite(d)) return "distortion: every coefficient must be finite";
  if (model == LensModel::kFisheye && !distortion.empty() && distortion.size() != 4)
    return "distortion: the fisheye model takes 4 coefficients (k1 k2 k3 k4)";
  if (model == LensModel::kRadialTangential && !distortion.empty() && distortion.size() != 4 &&
      distortion.size() != 5 && distortion.size() != 8)
    return "distortion: the radial-tangential model takes 4, 5 or 8 coefficients (k1 k2 p1 p2 [k3 [k4 k5 "
           "k6]])";
  return "";
}

Vec2d Project(const CameraIntrinsics& camera, const Vec3d& p) {
  const cv::Vec3d zero(0, 0, 0);
  const cv::Point2d px = internal::ProjectPoints(camera, {cv::Point3d(p.x, p.y, p.z)}, zero, zero)[0];
  return {px.x, px.y};
}

Rigid3d HeadFromCamera() { return {Quatd(0.0, 1.0, 0.0, 0.0), Vec3d(0.0)}; }

}  // namespace regard::tracking
