// Geometry vocabulary: GLM vectors and quaternions, and rigid transforms named after the frames
// they connect: `world_from_head * p_head == p_world` (COLMAP's convention).
//
// Frames used across regard:
//  - world: glTF's frame — right-handed, metres, +Y up.
//  - head:  the wearer's head (or the tracker's reference on the head) — right-handed, metres,
//           +X to the wearer's right, +Y up, -Z forward (a glTF camera looking where the wearer
//           faces). Each reader documents where the head frame's origin lies for its device.
#pragma once

#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <limits>

namespace regard {

using Vec2f = glm::vec2;
using Vec3f = glm::vec3;
using Vec2d = glm::dvec2;
using Vec3d = glm::dvec3;
using Quatd = glm::dquat;  // note GLM's constructor order: Quatd(w, x, y, z)

inline constexpr double kPi = 3.14159265358979323846;
constexpr double DegToRad(double deg) { return deg * (kPi / 180.0); }
constexpr double RadToDeg(double rad) { return rad * (180.0 / kPi); }

inline constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline const Vec3f kNaN3f{kNaNf, kNaNf, kNaNf};
inline const Vec2f kNaN2f{kNaNf, kNaNf};

inline bool IsFinite(const Vec3f& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool IsFinite(const Vec2f& v) { return std::isfinite(v.x) && std::isfinite(v.y); }
inline bool IsFinite(const Vec3d& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Angle between two directions in radians, accurate for tiny and near-opposite angles
// (atan2 of |a×b| and a·b); the inputs need not be unit length. NaN if either is zero or NaN.
double AngleBetween(const Vec3d& a, const Vec3d& b);
inline double AngleBetween(const Vec3f& a, const Vec3f& b) { return AngleBetween(Vec3d(a), Vec3d(b)); }

// A rigid transform target_from_source: p_target = rotation * p_source + translation.
struct Rigid3d {
  Quatd rotation{1.0, 0.0, 0.0, 0.0};
  Vec3d translation{0.0};

  Vec3d operator*(const Vec3d& p_source) const { return rotation * p_source + translation; }
  Vec3d Rotate(const Vec3d& d_source) const { return rotation * d_source; }
  // (a_from_b * b_from_c) == a_from_c
  Rigid3d operator*(const Rigid3d& b_from_c) const {
    return {rotation * b_from_c.rotation, rotation * b_from_c.translation + translation};
  }
  Rigid3d Inverse() const {
    Quatd inv = glm::conjugate(rotation);
    return {inv, -(inv * translation)};
  }
};

// Interpolates between two poses: linear in translation, spherical in rotation; t in [0, 1].
Rigid3d Interpolate(const Rigid3d& a, const Rigid3d& b, double t);

}  // namespace regard
