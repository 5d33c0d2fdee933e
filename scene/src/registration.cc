#include "regard/scene/registration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "regard/core/files.h"

namespace regard::scene {
namespace {

using nlohmann::json;

// A point's residual, world − (s · R · tracker + t), with R as an angle-axis and s = e^log_s.
struct PointCost {
  Vec3d tracker, world;
  template <class T>
  bool operator()(const T* angle_axis, const T* translation, const T* log_scale, T* r) const {
    const T p[3] = {T(tracker.x), T(tracker.y), T(tracker.z)};
    T q[3];
    ceres::AngleAxisRotatePoint(angle_axis, p, q);
    const T s = exp(log_scale[0]);
    r[0] = s * q[0] + translation[0] - T(world.x);
    r[1] = s * q[1] + translation[1] - T(world.y);
    r[2] = s * q[2] + translation[2] - T(world.z);
    return true;
  }
};

// The RMS distance of the points from their best-fitting line (metres): near 0 where they are all
// on one line or at one place.
double OffLine(const std::vector<Vec3d>& points) {
  Eigen::MatrixXd m(static_cast<Eigen::Index>(points.size()), 3);
  Vec3d mean(0.0);
  for (const Vec3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) m(static_cast<Eigen::Index>(i), k) = points[i][k] - mean[k];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m);
  const Eigen::Vector3d s = svd.singularValues();
  return std::sqrt((s[1] * s[1] + s[2] * s[2]) / static_cast<double>(points.size()));
}

// The closed form (Umeyama), then Ceres under a Huber loss, over the points `use`.
WorldFromTracker Fit(const std::vector<PointPair>& points, const std::vector<char>& use, const RegistrationOptions& o) {
  std::vector<const PointPair*> kept;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (use[i]) kept.push_back(&points[i]);
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(kept.size())), dst(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i)
    for (int k = 0; k < 3; ++k)
      src(k, static_cast<Eigen::Index>(i)) = kept[i]->tracker[k], dst(k, static_cast<Eigen::Index>(i)) = kept[i]->world[k];
  const Eigen::Matrix4d closed = Eigen::umeyama(src, dst, o.fit_scale);
  const double scale0 = closed.block<3, 1>(0, 0).norm();
  const Eigen::Matrix3d rot = closed.block<3, 3>(0, 0) / scale0;
  double aa[3], t[3] = {closed(0, 3), closed(1, 3), closed(2, 3)}, log_s = std::log(scale0);
  ceres::RotationMatrixToAngleAxis(ceres::ColumnMajorAdapter3x3(rot.data()), aa);
  ceres::Problem problem;
  for (const PointPair* p : kept)
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<PointCost, 3, 3, 3, 1>(new PointCost{p->tracker, p->world}),
                             new ceres::HuberLoss(o.huber_m), aa, t, &log_s);
  if (!o.fit_scale) problem.SetParameterBlockConstant(&log_s);
  ceres::Solver::Options so;
  so.max_num_iterations = 100;
  so.function_tolerance = 1e-14, so.parameter_tolerance = 1e-14, so.gradient_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  double q[4];
  ceres::AngleAxisToQuaternion(aa, q);
  WorldFromTracker w;
  w.rigid.rotation = glm::normalize(Quatd(q[0], q[1], q[2], q[3]));
  w.rigid.translation = Vec3d(t[0], t[1], t[2]);
  w.scale = std::exp(log_s);
  return w;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

std::string RegistrationOptions::Check() const {
  if (!(huber_m > 0)) return "huber_m: must be > 0";
  if (!(outlier_factor > 1)) return "outlier_factor: must be > 1";
  if (!(min_outlier_m >= 0)) return "min_outlier_m: must be >= 0";
  return "";
}

Result<Registration> FitRegistration(const std::vector<PointPair>& points, const RegistrationOptions& o) {
  if (std::string e = o.Check(); !e.empty()) return InvalidArgument("registration options: " + e);
  if (points.size() < 3)
    return InvalidArgument("registration: " + std::to_string(points.size()) +
                           " point(s); a rotation and translation need three or more, not all on one line");
  for (const PointPair& p : points)
    if (!IsFinite(p.tracker) || !IsFinite(p.world))
      return InvalidArgument("registration: point '" + p.name + "' is not finite");
  for (const bool world : {false, true}) {
    std::vector<Vec3d> v;
    for (const PointPair& p : points) v.push_back(world ? p.world : p.tracker);
    if (OffLine(v) < 1e-3)
      return InvalidArgument(std::string("registration: the points are all on one line in the ") +
                             (world ? "scene's" : "tracker's") +
                             " frame (within 1 mm), which leaves the rotation about it open: measure a point off "
                             "that line");
  }
  std::vector<char> use(points.size(), 1);
  auto residuals = [&](const WorldFromTracker& w) {
    std::vector<double> r;
    for (const PointPair& p : points) r.push_back(glm::length(w * p.tracker - p.world));
    return r;
  };
  WorldFromTracker w = Fit(points, use, o);
  std::vector<double> r = residuals(w);
  const double limit = std::max(o.outlier_factor * Median(r), o.min_outlier_m);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < points.size(); ++i) kept += (use[i] = r[i] <= limit);
  if (kept < points.size()) {
    std::vector<Vec3d> v;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (use[i]) v.push_back(points[i].tracker);
    if (kept < 3 || OffLine(v) < 1e-3)
      return InvalidArgument("registration: without the points that stand out (residual over " +
                             std::to_string(limit * 1000).substr(0, 5) +
                             " mm) too few remain off one line; measure more points, or check the ones named");
    w = Fit(points, use, o);
    r = residuals(w);
  }
  Registration reg;
  reg.world_from_tracker = w;
  double sq = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    reg.points.push_back({points[i].name, r[i], !use[i]});
    if (use[i])
      sq += r[i] * r[i];
    else
      reg.outliers.push_back(points[i].name);
  }
  reg.rms_m = std::sqrt(sq / static_cast<double>(kept));
  return reg;
}

std::string Registration::BriefReport() const {
  std::ostringstream o;
  o.precision(4);
  const Rigid3d& g = world_from_tracker.rigid;
  const double angle = RadToDeg(2 * std::acos(std::min(1.0, std::abs(g.rotation.w))));
  o << "registration: " << points.size() - outliers.size() << " of " << points.size() << " points, RMS "
    << rms_m * 1000 << " mm; rotation " << angle << " deg, translation (" << g.translation.x << ", " << g.translation.y
    << ", " << g.translation.z << ") m, scale " << world_from_tracker.scale << "\n";
  for (const PointResidual& p : points)
    o << "  point   " << p.name << ": " << p.residual_m * 1000 << " mm" << (p.outlier ? " (outlier, left out)" : "")
      << "\n";
  return o.str();
}

Result<std::vector<PointPair>> ReadPointPairs(const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(std::string text, ReadWholeFile(path, std::uint64_t{64} << 20));
  std::istringstream in(text);
  std::string line;
  const std::string header = "name,tracker_x,tracker_y,tracker_z,world_x,world_y,world_z";
  if (!std::getline(in, line)) return ParseError(path + ": empty (expected the header " + header + ")");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
  if (line != header) return ParseError(path + ":1: expected the header " + header + ", got '" + Excerpt(line, 80) + "'");
  std::vector<PointPair> out;
  for (int n = 2; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() != 7)
      return ParseError(path + ":" + std::to_string(n) + ": " + std::to_string(f.size()) + " fields, expected 7 (" +
                        header + ")");
    PointPair p;
    p.name = f[0];
    double v[6];
    for (int k = 0; k < 6; ++k) {
      const std::string& s = f[static_cast<std::size_t>(k + 1)];
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v[k]);
      if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v[k]))
        return ParseError(path + ":" + std::to_string(n) + ": field " + std::to_string(k + 2) +
                          ": expected a number (metres), got '" + Excerpt(s, 40) + "'");
    }
    p.tracker = Vec3d(v[0], v[1], v[2]), p.world = Vec3d(v[3], v[4], v[5]);
    out.push_back(p);
  }
  return out;
}

Status WriteRegistration(const Registration& r, const std::string& path) {
  const WorldFromTracker& w = r.world_from_tracker;
  json points = json::array();
  for (const PointResidual& p : r.points)
    points.push_back({{"name", p.name}, {"residual_m", p.residual_m}, {"outlier", p.outlier}});
  const json j = {{"world_from_tracker",
                   {{"rotation_wxyz", {w.rigid.rotation.w, w.rigid.rotation.x, w.rigid.rotation.y, w.rigid.rotation.z}},
                    {"translation_m", {w.rigid.translation.x, w.rigid.translation.y, w.rigid.translation.z}},
                    {"scale", w.scale}}},
                  {"rms_m", r.rms_m},
                  {"points", points}};
  return WriteFileAtomically(path, j.dump(2) + "\n");
}

Result<WorldFromTracker> ReadWorldFromTracker(const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(std::string text, ReadWholeFile(path, std::uint64_t{16} << 20));
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("world_from_tracker"))
    return ParseError(path + ": expected a registration (JSON with world_from_tracker, from regard register)");
  const json& w = j["world_from_tracker"];
  auto numbers = [&](const char* key, std::size_t n, double* out) -> Status {
    const json& a = w.contains(key) ? w[key] : json();
    if (!a.is_array() || a.size() != n)
      return ParseError(path + ": world_from_tracker." + key + ": expected an array of " + std::to_string(n) + " numbers");
    for (std::size_t i = 0; i < n; ++i) {
      if (!a[i].is_number() || !std::isfinite(a[i].get<double>()))
        return ParseError(path + ": world_from_tracker." + key + "[" + std::to_string(i) + "]: expected a number");
      out[i] = a[i].get<double>();
    }
    return OkStatus();
  };
  double q[4], t[3], s = 1;
  REGARD_RETURN_IF_ERROR(numbers("rotation_wxyz", 4, q));
  REGARD_RETURN_IF_ERROR(numbers("translation_m", 3, t));
  if (w.contains("scale")) {
    if (!w["scale"].is_number() || !(w["scale"].get<double>() > 0))
      return ParseError(path + ": world_from_tracker.scale: expected a number > 0");
    s = w["scale"].get<double>();
  }
  const Quatd rotation(q[0], q[1], q[2], q[3]);
  if (!(glm::length(rotation) > 0.5)) return ParseError(path + ": world_from_tracker.rotation_wxyz: not a rotation");
  WorldFromTracker out;
  out.rigid = {glm::normalize(rotation), Vec3d(t[0], t[1], t[2])};
  out.scale = s;
  return out;
}

}  // namespace regard::scene
