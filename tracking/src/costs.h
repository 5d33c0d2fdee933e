// Ceres residuals shared by the smoother and the map builder (internal to tracking/). A camera pose
// is world_from_camera as a unit quaternion (w, x, y, z) and the camera's centre in the world.
#pragma once

#include <ceres/rotation.h>

#include "regard/core/geometry.h"

namespace regard::tracking::internal {

// One corner: its normalized image coordinates against the world point seen through the pose,
// in sigmas of the corner noise (pixels through the focal lengths).
struct CornerCost {
  Vec3d world;
  double u, v, wx, wy;
  template <typename T>
  bool operator()(const T* q, const T* c, T* r) const {
    const T d[3] = {T(world.x) - c[0], T(world.y) - c[1], T(world.z) - c[2]};
    const T inverse[4] = {q[0], -q[1], -q[2], -q[3]};
    T p[3];
    ceres::UnitQuaternionRotatePoint(inverse, d, p);
    if (!(p[2] > T(1e-6))) return false;  // behind the camera
    r[0] = (p[0] / p[2] - T(u)) * T(wx);
    r[1] = (p[1] / p[2] - T(v)) * T(wy);
    return true;
  }
};

// A corner of a marker whose pose is adjusted too: the corner at `local` (metres, in the marker's
// frame: x right, y up, z out of its face) through world_from_marker (q, c), seen through the
// camera's pose, in sigmas of the corner noise.
struct MarkerCornerCost {
  Vec3d local;
  double u, v, wx, wy;
  template <typename T>
  bool operator()(const T* qc, const T* cc, const T* qm, const T* cm, T* r) const {
    const T l[3] = {T(local.x), T(local.y), T(local.z)};
    T w[3];
    ceres::UnitQuaternionRotatePoint(qm, l, w);
    const T world[3] = {w[0] + cm[0], w[1] + cm[1], w[2] + cm[2]};
    const T d[3] = {world[0] - cc[0], world[1] - cc[1], world[2] - cc[2]};
    const T inverse[4] = {qc[0], -qc[1], -qc[2], -qc[3]};
    T p[3];
    ceres::UnitQuaternionRotatePoint(inverse, d, p);
    if (!(p[2] > T(1e-6))) return false;
    r[0] = (p[0] / p[2] - T(u)) * T(wx);
    r[1] = (p[1] / p[2] - T(v)) * T(wy);
    return true;
  }
};

}  // namespace regard::tracking::internal
