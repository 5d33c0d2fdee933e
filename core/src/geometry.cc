#include "regard/core/geometry.h"

namespace regard {

double AngleBetween(const Vec3d& a, const Vec3d& b) {
  const double cross = glm::length(glm::cross(a, b));
  const double dot = glm::dot(a, b);
  if (!(glm::length(a) > 0.0) || !(glm::length(b) > 0.0)) return kNaN;
  return std::atan2(cross, dot);
}

Rigid3d Interpolate(const Rigid3d& a, const Rigid3d& b, double t) {
  return {glm::slerp(a.rotation, b.rotation, t), glm::mix(a.translation, b.translation, t)};
}

}  // namespace regard
