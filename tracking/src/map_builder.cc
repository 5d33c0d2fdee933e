// BuildMarkerMap: every frame's markers, the new markers placed from posed frames, then one bundle
// adjustment of the cameras and the new markers against the known ones.
#include "regard/tracking/map_builder.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/calib3d.hpp>
#include <optional>

#include "costs.h"
#include "opencv_types.h"
#include "regard/core/files.h"
#include "regard/tracking/pose.h"

namespace regard::tracking {

std::string MapBuildOptions::Check() const {
  if (!IsMarkerFamily(family))
    return "family: unknown '" + family + "' (expected one of " + MarkerFamilyNames() + ")";
  if (!(side_m > 0)) return "side_m: must be > 0 (metres)";
  if (min_frames < 2) return "min_frames: must be 2 or more";
  if (max_frames < 3) return "max_frames: must be 3 or more";
  if (!(corner_sigma_px > 0)) return "corner_sigma_px: must be > 0";
  return detect.Check();
}

namespace {

using Corners = std::array<Vec3d, 4>;

// The square of `side` in a marker's own frame (x right, y up, z out of its face), in Marker's
// corner order: top-left, top-right, bottom-right, bottom-left.
Corners LocalSquare(double side) {
  const double h = side / 2;
  return {Vec3d(-h, h, 0), Vec3d(h, h, 0), Vec3d(h, -h, 0), Vec3d(-h, -h, 0)};
}

Corners WorldCorners(const Rigid3d& world_from_marker, double side) {
  Corners c = LocalSquare(side);
  for (Vec3d& p : c) p = world_from_marker * p;
  return c;
}

// Every frame's sightings of the family (frames without any are kept empty: indices are frames).
Result<std::vector<std::vector<MarkerSighting>>> DetectAll(SceneVideoReader& video,
                                                           const MapBuildOptions& o) {
  std::vector<std::vector<MarkerSighting>> frames;
  VideoFrame f;
  while (true) {
    REGARD_ASSIGN_OR_RETURN(const bool more, video.Next(&f));
    if (!more) break;
    REGARD_ASSIGN_OR_RETURN(std::vector<MarkerSighting> s, DetectMarkers(f.image, o.family, o.detect));
    frames.push_back(std::move(s));
  }
  return frames;
}

// The camera's pose in a frame from the markers placed so far (ok poses only).
std::optional<Rigid3d> CameraPose(const std::vector<MarkerSighting>& seen, const MarkerMap& placed,
                                  const std::string& family, const CameraIntrinsics& camera) {
  const FramePose p = EstimatePose(seen, family, placed, camera);
  if (p.status != PoseStatus::kOk) return std::nullopt;
  return p.world_from_camera;
}

// A new marker's two mirror poses (IPPE on its square) carried into the world by the frame's pose.
std::vector<Rigid3d> Candidates(const MarkerSighting& s, const Rigid3d& world_from_camera,
                                const CameraIntrinsics& camera, double side) {
  std::vector<cv::Point2d> px;
  for (const Vec2d& c : s.corners) px.emplace_back(c.x, c.y);
  const std::vector<cv::Point2d> n = internal::Normalized(camera, px);
  std::vector<cv::Point3d> square;
  for (const Vec3d& p : LocalSquare(side)) square.emplace_back(p.x, p.y, p.z);
  std::vector<cv::Vec3d> rvecs, tvecs;
  cv::solvePnPGeneric(square, n, cv::Matx33d::eye(), cv::noArray(), rvecs, tvecs, false,
                      cv::SOLVEPNP_IPPE_SQUARE);
  std::vector<Rigid3d> out;
  for (std::size_t i = 0; i < rvecs.size(); ++i)
    out.push_back(world_from_camera * internal::FromRvecTvec(rvecs[i], tvecs[i]));
  return out;
}

// Sum of squared normalized reprojection errors of `corners` over the frames that saw the marker.
struct Sighted {
  Rigid3d world_from_camera;
  std::array<cv::Point2d, 4> normalized;
};
double Cost(const Corners& corners, const std::vector<Sighted>& seen) {
  double sum = 0;
  for (const Sighted& s : seen) {
    const Rigid3d camera_from_world = s.world_from_camera.Inverse();
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec3d p = camera_from_world * corners[k];
      if (!(p.z > 1e-6)) return std::numeric_limits<double>::infinity();
      const double du = p.x / p.z - s.normalized[k].x, dv = p.y / p.z - s.normalized[k].y;
      sum += du * du + dv * dv;
    }
  }
  return sum;
}

std::array<cv::Point2d, 4> NormalizedCorners(const MarkerSighting& s, const CameraIntrinsics& camera) {
  std::vector<cv::Point2d> px;
  for (const Vec2d& c : s.corners) px.emplace_back(c.x, c.y);
  const std::vector<cv::Point2d> n = internal::Normalized(camera, px);
  return {n[0], n[1], n[2], n[3]};
}

Marker NewMarker(const std::string& family, int id, const Corners& corners, double side) {
  Marker m;
  m.family = family, m.id = id, m.corners = corners, m.side_m = side;
  return m;
}

// World_from_marker of a square's corners (the inverse of WorldCorners).
Rigid3d PoseOf(const Corners& c) {
  const Vec3d x = glm::normalize(c[1] - c[0]), y0 = c[0] - c[3];
  const Vec3d z = glm::normalize(glm::cross(x, y0)), y = glm::cross(z, x);
  return {glm::quat_cast(glm::dmat3(x, y, z)), 0.25 * (c[0] + c[1] + c[2] + c[3])};
}

// New markers placed round by round: from the frames whose camera the placed markers pose, each
// unplaced marker seen in min_frames of them takes the candidate pose that fits all of them best.
// Returns the frames' camera poses from the last round.
std::vector<std::optional<Rigid3d>> PlaceMarkers(const std::vector<std::vector<MarkerSighting>>& frames,
                                                 const CameraIntrinsics& camera, const MapBuildOptions& o,
                                                 MarkerMap* placed, std::vector<int>* new_ids) {
  std::vector<std::optional<Rigid3d>> poses(frames.size());
  for (bool grew = true; grew;) {
    grew = false;
    for (std::size_t f = 0; f < frames.size(); ++f)
      poses[f] = CameraPose(frames[f], *placed, o.family, camera);
    std::map<int, std::vector<std::pair<std::size_t, const MarkerSighting*>>> unplaced;
    for (std::size_t f = 0; f < frames.size(); ++f) {
      if (!poses[f]) continue;
      for (const MarkerSighting& s : frames[f])
        if (!placed->Find(o.family, s.id)) unplaced[s.id].push_back({f, &s});
    }
    for (const auto& [id, seen] : unplaced) {
      if (seen.size() < o.min_frames) continue;
      std::vector<Sighted> sighted;
      for (const auto& [f, s] : seen) sighted.push_back({*poses[f], NormalizedCorners(*s, camera)});
      std::optional<Corners> best;
      double best_cost = std::numeric_limits<double>::infinity();
      for (const auto& [f, s] : seen)
        for (const Rigid3d& c : Candidates(*s, *poses[f], camera, o.side_m)) {
          const Corners corners = WorldCorners(c, o.side_m);
          const double cost = Cost(corners, sighted);
          if (cost < best_cost) best_cost = cost, best = corners;
        }
      if (!best) continue;
      placed->markers.push_back(NewMarker(o.family, id, *best, o.side_m));
      new_ids->push_back(id);
      grew = true;
    }
  }
  return poses;
}

struct Block {
  std::array<double, 4> q{1, 0, 0, 0};
  std::array<double, 3> c{0, 0, 0};
  explicit Block(const Rigid3d& r)
      : q{r.rotation.w, r.rotation.x, r.rotation.y, r.rotation.z},
        c{r.translation.x, r.translation.y, r.translation.z} {}
  Rigid3d ToRigid() const { return {glm::normalize(Quatd(q[0], q[1], q[2], q[3])), Vec3d(c[0], c[1], c[2])}; }
};

// One bundle adjustment: the cameras of `use` frames and the new markers, the known ones fixed.
// Returns the corners' reprojection RMS in pixels.
double Adjust(const std::vector<std::vector<MarkerSighting>>& frames, const std::vector<std::size_t>& use,
              const std::vector<std::optional<Rigid3d>>& poses, const std::vector<int>& new_ids,
              const CameraIntrinsics& camera, const MapBuildOptions& o, MarkerMap* map) {
  std::map<int, Block> markers;
  for (int id : new_ids) markers.emplace(id, Block(PoseOf(map->Find(o.family, id)->corners)));
  std::vector<Block> cams;
  for (std::size_t f : use) cams.emplace_back(*poses[f]);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::QuaternionManifold quaternion;
  auto* loss = new ceres::HuberLoss(3);
  const double wx = camera.fx / o.corner_sigma_px, wy = camera.fy / o.corner_sigma_px;
  const Corners local = LocalSquare(o.side_m);
  std::size_t residuals = 0;
  for (std::size_t i = 0; i < use.size(); ++i) {
    Block& cam = cams[i];
    for (const MarkerSighting& s : frames[use[i]]) {
      const Marker* m = map->Find(o.family, s.id);
      if (!m) continue;
      const std::array<cv::Point2d, 4> n = NormalizedCorners(s, camera);
      auto it = markers.find(s.id);
      for (std::size_t k = 0; k < 4; ++k, ++residuals) {
        if (it == markers.end()) {
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<internal::CornerCost, 2, 4, 3>(
                                       new internal::CornerCost{m->corners[k], n[k].x, n[k].y, wx, wy}),
                                   loss, cam.q.data(), cam.c.data());
        } else {
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<internal::MarkerCornerCost, 2, 4, 3, 4, 3>(
                                       new internal::MarkerCornerCost{local[k], n[k].x, n[k].y, wx, wy}),
                                   loss, cam.q.data(), cam.c.data(), it->second.q.data(),
                                   it->second.c.data());
        }
      }
    }
    problem.SetManifold(cam.q.data(), &quaternion);
  }
  for (auto& [id, b] : markers) problem.SetManifold(b.q.data(), &quaternion);
  if (residuals == 0) {
    delete loss;
    return 0;
  }
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::SPARSE_SCHUR;
  opt.max_num_iterations = 100;
  opt.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  for (Marker& m : map->markers) {
    auto it = markers.find(m.id);
    if (m.family == o.family && it != markers.end()) m.corners = WorldCorners(it->second.ToRigid(), o.side_m);
  }
  // The RMS in pixels over every corner of the adjusted frames, through the focal lengths.
  double sum = 0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < use.size(); ++i) {
    const Rigid3d camera_from_world = cams[i].ToRigid().Inverse();
    for (const MarkerSighting& s : frames[use[i]]) {
      const Marker* m = map->Find(o.family, s.id);
      if (!m) continue;
      const std::array<cv::Point2d, 4> n = NormalizedCorners(s, camera);
      for (std::size_t k = 0; k < 4; ++k, ++count) {
        const Vec3d p = camera_from_world * m->corners[k];
        const double du = (p.x / p.z - n[k].x) * camera.fx, dv = (p.y / p.z - n[k].y) * camera.fy;
        sum += du * du + dv * dv;
      }
    }
  }
  return count ? std::sqrt(sum / static_cast<double>(count)) : 0;
}

}  // namespace

Result<MarkerMap> BuildMarkerMap(SceneVideoReader& video, const MarkerMap& known,
                                 const CameraIntrinsics& camera, const MapBuildOptions& options,
                                 MapBuildStats* stats) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("build marker map: " + e);
  if (std::string e = camera.Check(); !e.empty()) return InvalidArgument("build marker map: camera " + e);
  MapBuildStats st;
  REGARD_ASSIGN_OR_RETURN(const std::vector<std::vector<MarkerSighting>> frames, DetectAll(video, options));
  st.frames = frames.size();
  std::vector<int> known_seen;
  for (const auto& f : frames)
    for (const MarkerSighting& s : f)
      if (known.Find(options.family, s.id) &&
          std::find(known_seen.begin(), known_seen.end(), s.id) == known_seen.end())
        known_seen.push_back(s.id);
  st.known_seen = known_seen.size();
  if (known_seen.size() < 3)
    return InvalidArgument("build marker map: " + std::to_string(known_seen.size()) + " of the map's " +
                           options.family +
                           " markers are seen in the video; three or more anchor the new ones");
  MarkerMap map = known;
  std::vector<int> new_ids;
  const std::vector<std::optional<Rigid3d>> poses = PlaceMarkers(frames, camera, options, &map, &new_ids);
  // The frames to adjust: posed ones that see a new marker, spread evenly over the video.
  std::vector<std::size_t> candidates;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (!poses[f]) continue;
    const bool sees_new = std::any_of(frames[f].begin(), frames[f].end(), [&](const MarkerSighting& s) {
      return std::find(new_ids.begin(), new_ids.end(), s.id) != new_ids.end();
    });
    if (sees_new) candidates.push_back(f);
  }
  std::vector<std::size_t> use;
  for (std::size_t k = 0; k < std::min(candidates.size(), options.max_frames); ++k)
    use.push_back(candidates[k * candidates.size() / std::min(candidates.size(), options.max_frames)]);
  st.adjusted_frames = use.size();
  if (!new_ids.empty()) st.rms_px = Adjust(frames, use, poses, new_ids, camera, options, &map);
  st.placed = new_ids;
  std::sort(st.placed.begin(), st.placed.end());
  for (const auto& f : frames)
    for (const MarkerSighting& s : f)
      if (!map.Find(options.family, s.id) &&
          std::find(st.left_out.begin(), st.left_out.end(), s.id) == st.left_out.end())
        st.left_out.push_back(s.id);
  std::sort(st.left_out.begin(), st.left_out.end());
  if (stats) *stats = st;
  return map;
}

std::string MarkerMapYaml(const MarkerMap& map) {
  std::string out = "markers:\n";
  for (const Marker& m : map.markers) {
    out += "  - {family: " + m.family + ", id: " + std::to_string(m.id) + ", corners: [";
    for (std::size_t k = 0; k < 4; ++k) {
      const Vec3d& c = m.corners[k];
      out += std::string(k ? ", " : "") + "[" + ExactText(c.x) + ", " + ExactText(c.y) + ", " +
             ExactText(c.z) + "]";
    }
    out += "]}\n";
  }
  return out;
}

}  // namespace regard::tracking
