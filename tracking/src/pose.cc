#include "regard/tracking/pose.h"

#include <cmath>
#include <opencv2/calib3d.hpp>

#include "opencv_types.h"

namespace regard::tracking {

const char* ToString(PoseStatus s) {
  switch (s) {
    case PoseStatus::kOk:
      return "ok";
    case PoseStatus::kNoMarkers:
      return "no markers";
    case PoseStatus::kAmbiguous:
      return "ambiguous";
    case PoseStatus::kRejected:
      return "rejected";
  }
  return "?";
}

std::string PoseOptions::Check() const {
  if (!(max_rms_px > 0)) return "max_rms_px: must be > 0";
  if (!(ambiguity_ratio > 0 && ambiguity_ratio < 1)) return "ambiguity_ratio: must be in (0, 1)";
  return "";
}

namespace {

// world_from_camera from OpenCV's camera_from_world (rvec, tvec).
Rigid3d WorldFromCamera(const cv::Vec3d& rvec, const cv::Vec3d& tvec) {
  return internal::FromRvecTvec(rvec, tvec).Inverse();
}

// OpenCV's rvec, tvec of camera_from_world.
void ToOpenCv(const Rigid3d& camera_from_world, cv::Vec3d* rvec, cv::Vec3d* tvec) {
  const glm::dmat3 r = glm::mat3_cast(camera_from_world.rotation);  // column-major: r[col][row]
  const cv::Matx33d m(r[0][0], r[1][0], r[2][0], r[0][1], r[1][1], r[2][1], r[0][2], r[1][2], r[2][2]);
  cv::Rodrigues(m, *rvec);
  *tvec = cv::Vec3d(camera_from_world.translation.x, camera_from_world.translation.y,
                    camera_from_world.translation.z);
}

double Rms(const std::vector<cv::Point3d>& world, const std::vector<cv::Point2d>& image,
           const cv::Vec3d& rvec, const cv::Vec3d& tvec, const CameraIntrinsics& camera) {
  const std::vector<cv::Point2d> projected = internal::ProjectPoints(camera, world, rvec, tvec);
  double sum = 0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    const cv::Point2d d = projected[i] - image[i];
    sum += d.dot(d);
  }
  return std::sqrt(sum / static_cast<double>(image.size()));
}

}  // namespace

FramePose EstimatePose(const std::vector<MarkerSighting>& sightings, const std::string& family,
                       const MarkerMap& map, const CameraIntrinsics& camera, const PoseOptions& options) {
  FramePose out;
  std::vector<cv::Point3d> world;
  std::vector<cv::Point2d> image;
  for (const MarkerSighting& s : sightings) {
    const Marker* m = map.Find(family, s.id);
    if (!m) continue;
    ++out.markers;
    for (std::size_t k = 0; k < 4; ++k) {
      world.emplace_back(m->corners[k].x, m->corners[k].y, m->corners[k].z);
      image.emplace_back(s.corners[k].x, s.corners[k].y);
    }
  }
  if (out.markers == 0) return out;
  // Pixels into normalized, undistorted image coordinates once, so that the solvers see a pinhole.
  const std::vector<cv::Point2d> normalized = internal::Normalized(camera, image);
  const cv::Matx33d identity = cv::Matx33d::eye();
  std::vector<cv::Vec3d> rvecs, tvecs;
  if (out.markers == 1) {
    // The square in its own frame (OpenCV's IPPE_SQUARE order), its two poses carried into the world.
    const Vec3d tl(world[0].x, world[0].y, world[0].z), tr(world[1].x, world[1].y, world[1].z),
        bl(world[3].x, world[3].y, world[3].z), br(world[2].x, world[2].y, world[2].z);
    const double h = 0.5 * glm::distance(tl, tr);
    const std::vector<cv::Point3d> square{{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
    cv::solvePnPGeneric(square, normalized, identity, cv::noArray(), rvecs, tvecs, false,
                        cv::SOLVEPNP_IPPE_SQUARE);
    const Vec3d x = glm::normalize(tr - tl), y0 = tl - bl;
    const Vec3d z = glm::normalize(glm::cross(x, y0)), y = glm::cross(z, x);
    const Rigid3d world_from_marker{glm::quat_cast(glm::dmat3(x, y, z)), 0.25 * (tl + tr + br + bl)};
    for (std::size_t i = 0; i < rvecs.size(); ++i) {
      const Rigid3d camera_from_world =
          WorldFromCamera(rvecs[i], tvecs[i]).Inverse() * world_from_marker.Inverse();
      ToOpenCv(camera_from_world, &rvecs[i], &tvecs[i]);
    }
  } else {
    cv::solvePnPGeneric(world, normalized, identity, cv::noArray(), rvecs, tvecs, false, cv::SOLVEPNP_SQPNP);
  }
  if (rvecs.empty()) {
    out.status = PoseStatus::kRejected;
    return out;
  }
  // Each solution refined on the pixels themselves (the lens included), the best kept.
  std::vector<double> rms(rvecs.size());
  for (std::size_t i = 0; i < rvecs.size(); ++i) {
    if (camera.model != LensModel::kFisheye)
      cv::solvePnPRefineLM(world, image, internal::CameraMatrix(camera),
                           internal::DistortionCoefficients(camera), rvecs[i], tvecs[i]);
    rms[i] = Rms(world, image, rvecs[i], tvecs[i], camera);
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < rms.size(); ++i)
    if (rms[i] < rms[best]) best = i;
  out.world_from_camera = WorldFromCamera(rvecs[best], tvecs[best]);
  out.rms_px = rms[best];
  if (!(out.rms_px <= options.max_rms_px)) {
    out.status = PoseStatus::kRejected;
    return out;
  }
  out.status = PoseStatus::kOk;
  if (out.markers == 1 && rms.size() > 1) {
    const double second = rms[1 - best];
    if (out.rms_px > options.ambiguity_ratio * second) {
      out.status = PoseStatus::kAmbiguous;
      out.alternative = WorldFromCamera(rvecs[1 - best], tvecs[1 - best]);
    }
  }
  return out;
}

}  // namespace regard::tracking
