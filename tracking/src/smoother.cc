// SmoothTrack: the camera's poses over a stretch of frames fitted at once to their markers' corners
// and to a constant-velocity prior (Ceres).
#include <ceres/ceres.h>
#include <ceres/manifold.h>
#include <ceres/rotation.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "costs.h"
#include "opencv_types.h"
#include "regard/tracking/track.h"

namespace regard::tracking {

std::string SmoothOptions::Check() const {
  if (!(corner_sigma_px > 0)) return "corner_sigma_px: must be > 0";
  if (!(robust_sigmas > 0)) return "robust_sigmas: must be > 0";
  if (!(acceleration_m_s2 > 0)) return "acceleration_m_s2: must be > 0";
  if (!(angular_acceleration_deg_s2 > 0)) return "angular_acceleration_deg_s2: must be > 0";
  if (!(max_gap_s > 0)) return "max_gap_s: must be > 0";
  if (window < 3) return "window: must be 3 frames or more";
  return "";
}

namespace {

// A frame's pose as the solver holds it: world_from_camera's rotation (w, x, y, z) and the camera's
// centre in the world.
struct PoseBlock {
  std::array<double, 4> q{1, 0, 0, 0};
  std::array<double, 3> c{0, 0, 0};
};

PoseBlock ToBlock(const Rigid3d& world_from_camera) {
  const Quatd& r = world_from_camera.rotation;
  const Vec3d& t = world_from_camera.translation;
  return {{r.w, r.x, r.y, r.z}, {t.x, t.y, t.z}};
}
Rigid3d FromBlock(const PoseBlock& b) {
  return {glm::normalize(Quatd(b.q[0], b.q[1], b.q[2], b.q[3])), Vec3d(b.c[0], b.c[1], b.c[2])};
}

using internal::CornerCost;

// Three neighbouring frames: the change of velocity and of angular velocity (world frame) between
// their two intervals, in sigmas of the head's acceleration over the intervals' mean.
struct PriorCost {
  double dt1, dt2, wt, wr;
  template <typename T>
  void Increment(const T* from, const T* to, T* omega) const {
    const T inverse[4] = {from[0], -from[1], -from[2], -from[3]};
    T d[4];
    ceres::QuaternionProduct(to, inverse, d);
    ceres::QuaternionToAngleAxis(d, omega);
  }
  template <typename T>
  bool operator()(const T* qa, const T* ca, const T* qb, const T* cb, const T* qc, const T* cc, T* r) const {
    T w1[3], w2[3];
    Increment(qa, qb, w1);
    Increment(qb, qc, w2);
    for (int k = 0; k < 3; ++k) {
      r[k] = ((cc[k] - cb[k]) / T(dt2) - (cb[k] - ca[k]) / T(dt1)) * T(wt);
      r[3 + k] = (w2[k] / T(dt2) - w1[k] / T(dt1)) * T(wr);
    }
    return true;
  }
};

// The frame's corners (normalized) with their markers' world corners.
struct Observations {
  std::vector<Vec3d> world;
  std::vector<cv::Point2d> normalized;
};

Observations ObservationsOf(const TrackedFrame& f, const MarkerMap& map, const std::string& family,
                            const CameraIntrinsics& camera) {
  Observations o;
  std::vector<cv::Point2d> pixels;
  for (const MarkerSighting& s : f.sightings) {
    const Marker* m = map.Find(family, s.id);
    if (!m) continue;
    for (std::size_t k = 0; k < 4; ++k) {
      o.world.push_back(m->corners[k]);
      pixels.emplace_back(s.corners[k].x, s.corners[k].y);
    }
  }
  o.normalized = internal::Normalized(camera, pixels);
  return o;
}

// The corners' reprojection RMS in pixels (through the focal lengths) for a pose.
double RmsPx(const Observations& o, const Rigid3d& world_from_camera, const CameraIntrinsics& camera) {
  const Rigid3d camera_from_world = world_from_camera.Inverse();
  double sum = 0;
  for (std::size_t i = 0; i < o.world.size(); ++i) {
    const Vec3d p = camera_from_world * o.world[i];
    if (!(p.z > 1e-6)) return std::numeric_limits<double>::infinity();
    const double du = (p.x / p.z - o.normalized[i].x) * camera.fx,
                 dv = (p.y / p.z - o.normalized[i].y) * camera.fy;
    sum += du * du + dv * dv;
  }
  return o.world.empty() ? 0 : std::sqrt(sum / static_cast<double>(o.world.size()));
}

// Frames that take part: those with a marker of the map, whether or not their own pose held.
bool TakesPart(const TrackedFrame& f) {
  return f.pose.status != PoseStatus::kNoMarkers && !f.sightings.empty();
}

// The starting pose for frame ids[i] of a stretch: its own where it was ok; else that of the nearest
// ok frame of the stretch (its own where there is none).
Rigid3d StartOf(const std::vector<TrackedFrame>& f, const std::vector<std::size_t>& ids, std::size_t i) {
  if (f[ids[i]].pose.status == PoseStatus::kOk) return f[ids[i]].pose.world_from_camera;
  for (std::size_t d = 1; d < ids.size(); ++d) {
    if (i >= d && f[ids[i - d]].pose.status == PoseStatus::kOk) return f[ids[i - d]].pose.world_from_camera;
    if (i + d < ids.size() && f[ids[i + d]].pose.status == PoseStatus::kOk)
      return f[ids[i + d]].pose.world_from_camera;
  }
  return f[ids[i]].pose.world_from_camera;
}

// One window of a stretch: frames ids[from, to), the first `fixed` of them held where an earlier
// window left them. Returns false where Ceres found no usable solution (the frames keep their own).
bool SolveWindow(std::vector<TrackedFrame>* frames, const std::vector<std::size_t>& ids, std::size_t from,
                 std::size_t to, std::size_t fixed, const std::vector<Observations>& obs,
                 const CameraIntrinsics& camera, const TrackOptions& options) {
  std::vector<TrackedFrame>& f = *frames;
  const SmoothOptions& so = options.smooth;
  std::vector<PoseBlock> blocks(to - from);
  for (std::size_t i = from; i < to; ++i)
    blocks[i - from] = ToBlock(i - from < fixed ? f[ids[i]].pose.world_from_camera : StartOf(f, ids, i));
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::QuaternionManifold quaternion;
  auto* loss = new ceres::HuberLoss(so.robust_sigmas);  // shared by the corners; the problem deletes it once
  for (std::size_t i = from; i < to; ++i) {
    PoseBlock& b = blocks[i - from];
    const Observations& o = obs[i];
    for (std::size_t k = 0; k < o.world.size(); ++k) {
      auto* cost = new ceres::AutoDiffCostFunction<CornerCost, 2, 4, 3>(
          new CornerCost{o.world[k], o.normalized[k].x, o.normalized[k].y, camera.fx / so.corner_sigma_px,
                         camera.fy / so.corner_sigma_px});
      problem.AddResidualBlock(cost, loss, b.q.data(), b.c.data());
    }
    problem.SetManifold(b.q.data(), &quaternion);
    if (i - from < fixed) {
      problem.SetParameterBlockConstant(b.q.data());
      problem.SetParameterBlockConstant(b.c.data());
    }
  }
  const double sa = so.acceleration_m_s2, sr = DegToRad(so.angular_acceleration_deg_s2);
  for (std::size_t i = from + 1; i + 1 < to; ++i) {
    const double dt1 = 1e-9 * static_cast<double>(f[ids[i]].time - f[ids[i - 1]].time);
    const double dt2 = 1e-9 * static_cast<double>(f[ids[i + 1]].time - f[ids[i]].time);
    if (!(dt1 > 0) || !(dt2 > 0)) continue;
    const double span = 0.5 * (dt1 + dt2);
    PoseBlock &a = blocks[i - 1 - from], &b = blocks[i - from], &c = blocks[i + 1 - from];
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PriorCost, 6, 4, 3, 4, 3, 4, 3>(
                                 new PriorCost{dt1, dt2, 1 / (sa * span), 1 / (sr * span)}),
                             nullptr, a.q.data(), a.c.data(), b.q.data(), b.c.data(), c.q.data(), c.c.data());
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  opt.max_num_iterations = 50;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  if (!summary.IsSolutionUsable()) return false;
  for (std::size_t i = from + fixed; i < to; ++i) {
    TrackedFrame& t = f[ids[i]];
    t.pose.world_from_camera = FromBlock(blocks[i - from]);
    t.pose.rms_px = RmsPx(obs[i], t.pose.world_from_camera, camera);
    t.pose.status = t.pose.rms_px <= options.pose.max_rms_px ? PoseStatus::kOk : PoseStatus::kRejected;
    t.smoothed = true;
  }
  return true;
}

}  // namespace

Result<std::size_t> SmoothTrack(std::vector<TrackedFrame>* frames, const MarkerMap& map,
                                const CameraIntrinsics& camera, const TrackOptions& options) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("smooth track: " + e);
  std::vector<TrackedFrame>& f = *frames;
  const Timestamp gap = FromSeconds(options.smooth.max_gap_s);
  std::size_t posed = 0;
  std::size_t i = 0;
  while (i < f.size()) {
    // A stretch: frames that take part, none further than max_gap_s from the one before.
    std::vector<std::size_t> ids;
    for (; i < f.size(); ++i) {
      if (!TakesPart(f[i])) {
        if (!ids.empty() && f[i].time - f[ids.back()].time > gap) break;
        continue;
      }
      if (!ids.empty() && f[i].time - f[ids.back()].time > gap) break;
      ids.push_back(i);
    }
    const bool any_ok = std::any_of(ids.begin(), ids.end(),
                                    [&](std::size_t k) { return f[k].pose.status == PoseStatus::kOk; });
    if (ids.size() < 3 || !any_ok) continue;
    std::vector<Observations> obs;
    obs.reserve(ids.size());
    for (std::size_t k : ids) obs.push_back(ObservationsOf(f[k], map, options.family, camera));
    const std::size_t step = options.smooth.window - 2;
    for (std::size_t from = 0; from + 2 < ids.size(); from += step) {
      const std::size_t fixed = from == 0 ? 0 : 2, to = std::min(ids.size(), from + options.smooth.window);
      if (SolveWindow(frames, ids, from, to, fixed, obs, camera, options)) posed += to - from - fixed;
    }
  }
  return posed;
}

}  // namespace regard::tracking
