// Internal: the vendor frame conversions, each written once. The head frame is x right, y up,
// -z forward, metres (core/geometry.h); the world frame is glTF's (right-handed, +Y up).
#pragma once

#include <string>
#include <string_view>
#include <unordered_map>

#include "regard/core/geometry.h"
#include "regard/core/recording.h"

namespace regard::ingest::detail {

// Frames with x to the wearer's left, y up, z forward (Tobii glasses, SRanipal): (-x, y, -z).
inline Vec3f FromLeftUpForward(double x, double y, double z, double scale) {
  return Vec3f(static_cast<float>(-x * scale), static_cast<float>(y * scale), static_cast<float>(-z * scale));
}
// Camera frames with x right, y down, z forward (Pupil's scene camera): (x, -y, -z).
inline Vec3f FromRightDownForward(double x, double y, double z, double scale) {
  return Vec3f(static_cast<float>(x * scale), static_cast<float>(-y * scale), static_cast<float>(-z * scale));
}
// Unity's left-handed frames (x right, y up, z forward) -> right-handed with -z forward: (x, y, -z).
inline Vec3d FromUnity(double x, double y, double z) { return {x, y, -z}; }

// Unity's Transform.eulerAngles (degrees; applied z, then x, then y, i.e. q = qy * qx * qz) of a
// head in a Unity world -> world_from_head rotation in regard's frames. Both Unity frames are
// mirrored in z (S = diag(1, 1, -1)), so R = S R_unity S, which for a quaternion is (w, -x, -y, z).
inline Quatd UnityEulerToRotation(double ex_deg, double ey_deg, double ez_deg) {
  const Quatd qx = glm::angleAxis(DegToRad(ex_deg), Vec3d(1, 0, 0));
  const Quatd qy = glm::angleAxis(DegToRad(ey_deg), Vec3d(0, 1, 0));
  const Quatd qz = glm::angleAxis(DegToRad(ez_deg), Vec3d(0, 0, 1));
  const Quatd u = qy * qx * qz;
  return Quatd(u.w, -u.x, -u.y, u.z);
}

// Sets a unit direction (NaN-safe); false if the vector is zero or not finite.
inline bool SetDirection(EyeSample* e, const Vec3f& d) {
  const float len = glm::length(d);
  if (!std::isfinite(len) || len < 0.5f) return false;
  e->direction = d / len;
  return true;
}

// Collects a per-sample categorical column into a SampleLabels (code 0 = empty).
class LabelBuilder {
 public:
  explicit LabelBuilder(std::string name) {
    labels_.name = std::move(name);
    labels_.dictionary.push_back("");
    index_.emplace("", 0);
  }
  void Add(std::string_view value) {
    auto it = index_.find(std::string(value));
    if (it == index_.end()) {
      it = index_.emplace(std::string(value), static_cast<std::uint32_t>(labels_.dictionary.size())).first;
      labels_.dictionary.emplace_back(value);
    }
    labels_.codes.push_back(it->second);
  }
  SampleLabels Take() { return std::move(labels_); }

 private:
  SampleLabels labels_;
  std::unordered_map<std::string, std::uint32_t> index_;
};

}  // namespace regard::ingest::detail
