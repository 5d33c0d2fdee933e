#include "regard/gaze/rays.h"

#include <cmath>

namespace regard::gaze {

const char* ToString(RayEye eye) {
  return eye == RayEye::kLeft ? "left" : eye == RayEye::kRight ? "right" : "cyclopean";
}

bool ParseRayEye(const std::string& name, RayEye* out) {
  for (RayEye e : {RayEye::kCyclopean, RayEye::kLeft, RayEye::kRight})
    if (name == ToString(e)) return *out = e, true;
  return false;
}
WorldRays RaysOf(const ViewingEvent& e) {
  WorldRays r;
  if (!e.world_from_head) return r;
  const Rigid3d& pose = *e.world_from_head;
  Vec3d origin_sum(0.0), dir_sum(0.0);
  int origins = 0, dirs = 0;
  for (int k = 0; k < 2; ++k) {
    const Vec3d& o = e.eye_origin[static_cast<std::size_t>(k)];
    const Vec3d& d = e.eye_direction[static_cast<std::size_t>(k)];
    if (IsFinite(o)) origin_sum += o, ++origins;
    if (!IsFinite(d) || !(glm::length(d) > 0)) continue;
    dir_sum += glm::normalize(d), ++dirs;
    const Vec3d eye_origin = IsFinite(o) ? o : Vec3d(0.0);
    const scene::Ray ray{pose * eye_origin, glm::normalize(pose.Rotate(d))};
    (k == 0 ? r.left : r.right) = ray;
  }
  const Vec3d centre = origins ? origin_sum / static_cast<double>(origins) : Vec3d(0.0);
  Vec3d dir(kNaN);
  if (dirs > 0 && glm::length(dir_sum) > 0) {
    dir = glm::normalize(pose.Rotate(dir_sum));
  } else if (IsFinite(e.direction) && glm::length(e.direction) > 0) {
    dir =
        e.frame == GazeFrame::kWorld ? glm::normalize(e.direction) : glm::normalize(pose.Rotate(e.direction));
  }
  if (IsFinite(dir)) r.cyclopean = scene::Ray{pose * centre, dir};
  return r;
}

}  // namespace regard::gaze
