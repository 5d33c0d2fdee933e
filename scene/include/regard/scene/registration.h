// Scene registration: the transform from a tracker's frame (motion capture, a VR play area, a
// tracking system's world) into the scene's glTF world, from three or more points measured in both.
//
// world = scale · R · tracker + t. The closed form (Umeyama 1991, Eigen's implementation) starts
// it; Ceres refines it under a Huber loss, so that one bad measurement pulls little; points whose
// residual stands far out from the rest are named as outliers and the fit is made again without
// them. A head or object pose measured in the tracker's frame is then world_from_tracker · pose.
#pragma once

#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/status.h"

namespace regard::scene {

struct PointPair {
  std::string name;
  Vec3d tracker{0.0};  // metres, in the tracker's frame
  Vec3d world{0.0};    // metres, in the scene's world frame (glTF: right-handed, +Y up)
};

struct RegistrationOptions {
  bool fit_scale = false;      // a similarity (a tracker in other units, a scaled model) instead of a rigid fit
  double huber_m = 0.005;      // the robust loss's scale: residuals beyond it count linearly
  // A point is an outlier where its residual exceeds `outlier_factor` times the median residual and
  // `min_outlier_m` (so that a near-perfect fit does not call its noise outliers).
  double outlier_factor = 5.0;
  double min_outlier_m = 0.005;
  std::string Check() const;
};

// world_from_tracker as a similarity: world = scale · (rotation · tracker) + translation.
struct WorldFromTracker {
  Rigid3d rigid;       // rotation and translation
  double scale = 1.0;
  Vec3d operator*(const Vec3d& p) const { return rigid.rotation * p * scale + rigid.translation; }
  // A pose measured in the tracker's frame (tracker_from_node) as world_from_node.
  Rigid3d Apply(const Rigid3d& tracker_from_node) const {
    return {rigid.rotation * tracker_from_node.rotation, *this * tracker_from_node.translation};
  }
};

struct PointResidual {
  std::string name;
  double residual_m = 0;  // |world − fitted(tracker)|
  bool outlier = false;   // left out of the final fit
};

struct Registration {
  WorldFromTracker world_from_tracker;
  double rms_m = 0;  // over the points kept
  std::vector<PointResidual> points;  // in the input's order
  std::vector<std::string> outliers;  // the names of those left out
  std::string BriefReport() const;
};

// Errors: fewer than three points, points (tracker or world) that are all on one line or
// (nearly) at one place, options that break their rules, or a fit that leaves fewer than three
// points after the outliers.
Result<Registration> FitRegistration(const std::vector<PointPair>& points, const RegistrationOptions& options = {});

// Points from a CSV: name,tracker_x,tracker_y,tracker_z,world_x,world_y,world_z (metres). Errors
// name the file, line and field.
Result<std::vector<PointPair>> ReadPointPairs(const std::string& path);

// The transform as JSON ({"rotation_wxyz", "translation_m", "scale", "rms_m", "points"}) and back.
Status WriteRegistration(const Registration& r, const std::string& path);
Result<WorldFromTracker> ReadWorldFromTracker(const std::string& path);

}  // namespace regard::scene
