#include "regard/gaze/calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "regard/gaze/vergence.h"

namespace regard::gaze {

std::string CalibrationOptions::Check() const {
  if (!(position_prior_m > 0)) return "position_prior_m: must be > 0";
  if (!(robust_loss_deg > 0)) return "robust_loss_deg: must be > 0";
  if (!(skip_ms >= 0)) return "skip_ms: must be >= 0";
  if (max_iterations < 1) return "max_iterations: must be >= 1";
  return "";
}

double Calibration::CorrectDepth(double z) const {
  if (!has_depth_correction) return z;
  const double inv = depth_alpha / z + depth_beta;
  return inv > 0 ? 1.0 / inv : kNaN;
}

namespace {

Vec3d Rotate(const Vec3d& aa, const Vec3d& v) {
  const double angle = glm::length(aa);
  if (angle == 0) return v;
  return glm::angleAxis(angle, aa / angle) * v;
}

// One eye's ray at one sample, with the target in the head frame.
struct Obs {
  int eye = 0;
  std::size_t target = 0;
  std::size_t sample = 0;
  Vec3d origin, direction, target_head;
};

// The angular residual (degrees, as a 3-vector difference of unit vectors) of a corrected ray.
struct RayCost {
  Obs obs;
  Eigen::Matrix3d basis;  // rotation parameters p map to the angle-axis basis · p
  template <typename T>
  bool operator()(const T* p, const T* delta, T* r) const {
    T aa[3], d[3] = {T(obs.direction.x), T(obs.direction.y), T(obs.direction.z)}, rd[3];
    for (int i = 0; i < 3; ++i) aa[i] = T(basis(i, 0)) * p[0] + T(basis(i, 1)) * p[1] + T(basis(i, 2)) * p[2];
    ceres::AngleAxisRotatePoint(aa, d, rd);
    T v[3] = {T(obs.target_head.x) - (T(obs.origin.x) + delta[0]),
              T(obs.target_head.y) - (T(obs.origin.y) + delta[1]),
              T(obs.target_head.z) - (T(obs.origin.z) + delta[2])};
    const T n = ceres::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    const double k = 180.0 / kPi;
    for (int i = 0; i < 3; ++i) r[i] = (rd[i] - v[i] / n) * T(k);
    return true;
  }
};

struct PriorCost {
  double sigma;
  template <typename T>
  bool operator()(const T* delta, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = delta[i] / T(sigma);
    return true;
  }
};

struct DepthCost {
  double raw, truth;
  template <typename T>
  bool operator()(const T* ab, T* r) const {
    // In metres near the truth: (1/Z' - 1/Z) · Z².
    r[0] = (ab[0] / T(raw) + ab[1] - T(1.0 / truth)) * T(truth * truth);
    return true;
  }
};

double Median(std::vector<double> v) {
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

void ApplyCalibration(const Calibration& c, Recording* rec) {
  GazeSamples& s = rec->samples;
  for (int k = 0; k < 2; ++k) {
    const Eye eye = static_cast<Eye>(k);
    if (!s.eye(eye).has(field::kDirection)) continue;
    EyeColumns& col = s.mutable_eye(eye);
    const EyeCorrection& e = c.eyes[static_cast<std::size_t>(k)];
    for (auto& d : col.direction)
      if (IsFinite(d)) d = Vec3f(Rotate(e.rotation, Vec3d(d)));
    if (col.origin.empty()) continue;
    for (auto& o : col.origin)
      if (IsFinite(o)) o = Vec3f(Vec3d(o) + e.position_offset_m);
  }
  rec->info.conversions.push_back(
      "eye rays corrected by a calibration fit (rotation offsets" +
      std::string(glm::length(c.eyes[0].position_offset_m) + glm::length(c.eyes[1].position_offset_m) > 0
                      ? ", eye-position offsets)"
                      : ")"));
}

void ApplyCalibration(const Calibration& c, std::vector<ViewingEvent>* events) {
  for (ViewingEvent& e : *events)
    for (std::size_t k = 0; k < 2; ++k) {
      const EyeCorrection& ec = c.eyes[k];
      if (IsFinite(e.eye_direction[k])) e.eye_direction[k] = Rotate(ec.rotation, e.eye_direction[k]);
      if (IsFinite(e.eye_origin[k])) e.eye_origin[k] += ec.position_offset_m;
    }
}

std::string CalibrationSummary::BriefReport() const {
  std::ostringstream o;
  o.precision(3);
  o << "calibration: " << (converged ? "converged" : "did not converge") << " in " << iterations
    << " iterations; fit RMS " << fit_rms_deg << " deg";
  if (std::isfinite(held_out_rms_deg))
    o << "; held-out RMS " << held_out_rms_deg << " deg, mean " << held_out_mean_deg << " deg";
  o << "\n";
  for (const std::string& f : fitted) o << "  fitted  " << f << "\n";
  for (const std::string& f : frozen) o << "  frozen  " << f << "\n";
  for (const std::string& w : warnings) o << "  warning " << w << "\n";
  for (const TargetResidual& t : targets) {
    o << "  target  " << t.name << (t.held_out ? " (held out)" : "") << ": " << t.samples << " samples, left "
      << t.mean_deg[0] << " deg, right " << t.mean_deg[1] << " deg";
    if (std::isfinite(t.depth_error_m)) o << ", depth error " << t.depth_error_m << " m";
    o << "\n";
  }
  return o.str();
}

Result<CalibrationResult> FitCalibration(const Recording& rec, const std::vector<CalibrationTarget>& targets,
                                         const CalibrationOptions& o) {
  if (std::string e = o.Check(); !e.empty()) return InvalidArgument("calibration options: " + e);
  const GazeSamples& s = rec.samples;
  if (o.targets_frame == TargetsFrame::kWorld && rec.head_poses.empty())
    return InvalidArgument(
        "calibration targets in the world frame need the head's pose over time, and the recording has none: "
        "give the head poses (--head-poses, or head_poses in a study file), or give the targets in the head "
        "frame");
  const std::vector<PoseSample> poses =
      o.targets_frame == TargetsFrame::kHead ? std::vector<PoseSample>{} : SortedHeadPoses(rec);
  if (poses.empty())
    for (const CalibrationTarget& t : targets) {
      if (!IsFinite(t.position)) continue;  // named below
      const double distance = glm::length(t.position);
      const double off_deg = distance > 0 ? RadToDeg(std::acos(std::clamp(-t.position.z / distance, -1.0, 1.0))) : 0;
      if (distance >= 0.05 && off_deg <= 60) continue;
      char where[160];
      std::snprintf(where, sizeof where, "(%.3g, %.3g, %.3g) m is %s", t.position.x, t.position.y, t.position.z,
                    distance < 0.05 ? "at the eyes" : (std::to_string(static_cast<int>(off_deg)) + "° from straight ahead").c_str());
      return InvalidArgument("calibration target '" + t.name + "' at " + where +
                             " in the head frame (x right, y up, −z forward): a calibration target lies in front "
                             "of the eyes. Targets in the world frame need the head's poses (--head-poses, or "
                             "head_poses in a study file); targets in the head frame may be at most 60° off");
    }
  const std::vector<Timestamp>& time = s.time();
  std::vector<Obs> obs;
  std::vector<std::size_t> per_target(targets.size(), 0);
  for (std::size_t ti = 0; ti < targets.size(); ++ti) {
    const CalibrationTarget& t = targets[ti];
    if (!IsFinite(t.position))
      return InvalidArgument("calibration target '" + t.name + "': position is not finite");
    const Timestamp from = t.start + static_cast<Duration>(o.skip_ms * 1e6);
    const auto lo = std::lower_bound(time.begin(), time.end(), from) - time.begin();
    const auto hi = std::upper_bound(time.begin(), time.end(), t.end) - time.begin();
    for (auto i = static_cast<std::size_t>(lo); i < static_cast<std::size_t>(hi); ++i) {
      Vec3d target_head = t.position;
      if (!poses.empty()) {
        const std::optional<Rigid3d> pose = HeadPoseAt(poses, time[i]);
        if (!pose) continue;
        target_head = pose->Inverse() * t.position;
      }
      for (int k = 0; k < 2; ++k) {
        const Eye eye = static_cast<Eye>(k);
        if (!s.eye(eye).has(field::kDirection) || s.eye(eye).status[i] != SampleStatus::kValid) continue;
        const Vec3d d(s.eye(eye).direction[i]);
        const Vec3d origin = s.eye(eye).has(field::kOrigin) ? Vec3d(s.eye(eye).origin[i]) : Vec3d(0.0);
        if (!IsFinite(d) || !IsFinite(origin)) continue;
        obs.push_back(Obs{k, ti, i, origin, glm::normalize(d), target_head});
        ++per_target[ti];
      }
    }
    if (per_target[ti] == 0)
      return InvalidArgument("calibration target '" + t.name + "': no valid eye samples between " +
                             std::to_string(ToSeconds(from - time.front())) + " s and " +
                             std::to_string(ToSeconds(t.end - time.front())) +
                             " s from the recording's start" + (poses.empty() ? "" : " with a head pose"));
  }
  // Geometry of the fitted targets, seen from the head: their depths and directions.
  std::vector<double> depths;
  std::vector<Vec3d> dirs;
  for (std::size_t ti = 0; ti < targets.size(); ++ti) {
    if (targets[ti].held_out) continue;
    Vec3d sum(0.0);
    int n = 0;
    for (const Obs& x : obs)
      if (x.target == ti) sum += x.target_head - x.origin, ++n;
    const Vec3d mean = sum / static_cast<double>(n);
    depths.push_back(glm::length(mean));
    dirs.push_back(glm::normalize(mean));
  }
  if (dirs.empty())
    return InvalidArgument("calibration: every target is held out; at least one must be fitted");
  std::sort(depths.begin(), depths.end());
  int distinct_depths = 1;
  for (std::size_t i = 1; i < depths.size(); ++i)
    if (depths[i] > depths[i - 1] * 1.1) ++distinct_depths;
  double spread_deg = 0;
  for (const Vec3d& a : dirs)
    for (const Vec3d& b : dirs) spread_deg = std::max(spread_deg, RadToDeg(AngleBetween(a, b)));
  Vec3d m(0.0);
  for (const Vec3d& d : dirs) m += d;
  m = glm::normalize(m);
  const Vec3d e1 = glm::normalize(glm::cross(m, std::abs(m.y) < 0.9 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0)));
  const Vec3d e2 = glm::cross(m, e1);
  Eigen::Matrix3d basis;
  basis << e1.x, e2.x, m.x, e1.y, e2.y, m.y, e1.z, e2.z, m.z;

  CalibrationResult result;
  CalibrationSummary& sum = result.summary;
  bool fit_roll = o.fit_rotations, fit_positions = o.fit_positions, fit_depth = o.fit_depth;
  char buf[256];
  if (o.fit_rotations && spread_deg < 2.0) {
    fit_roll = false;
    std::snprintf(
        buf, sizeof buf,
        "rotation about the line of sight: the fitted targets lie within %.1f deg of one direction, "
        "so roll cannot be told apart (yaw and pitch fitted)",
        spread_deg);
    sum.frozen.push_back(buf);
  }
  if (o.fit_positions && distinct_depths < 2) {
    fit_positions = false;
    std::snprintf(
        buf, sizeof buf,
        "eye positions: all fitted targets at one depth (%.2f m); without parallax a position offset "
        "cannot be told from a rotation",
        depths.front());
    sum.frozen.push_back(buf);
  }
  if (o.fit_positions && fit_positions && spread_deg < 2.0) {
    fit_positions = false;
    sum.frozen.push_back(
        "eye positions: the fitted targets lie in one direction from the eyes (in a line through them); the "
        "offset "
        "along it cannot be fitted");
  }
  if (o.fit_depth && distinct_depths < 3) {
    fit_depth = false;
    sum.frozen.push_back("depth correction: needs fitted targets at three or more depths, found " +
                         std::to_string(distinct_depths));
  }
  if (!o.fit_rotations) sum.frozen.push_back("rotations: not asked for");

  double p[2][3] = {{0, 0, 0}, {0, 0, 0}}, delta[2][3] = {{0, 0, 0}, {0, 0, 0}};
  ceres::Problem problem;
  const int eyes_seen = [&] {
    int mask = 0;
    for (const Obs& x : obs) mask |= 1 << x.eye;
    return mask;
  }();
  for (const Obs& x : obs) {
    if (targets[x.target].held_out) continue;
    auto* cost = new ceres::AutoDiffCostFunction<RayCost, 3, 3, 3>(new RayCost{x, basis});
    problem.AddResidualBlock(cost, new ceres::HuberLoss(o.robust_loss_deg), p[x.eye], delta[x.eye]);
  }
  for (int k = 0; k < 2; ++k) {
    if (!(eyes_seen & (1 << k)) || !problem.HasParameterBlock(p[k])) continue;
    const char* name = k == 0 ? "left" : "right";
    if (!o.fit_rotations) {
      problem.SetParameterBlockConstant(p[k]);
    } else if (!fit_roll) {
      problem.SetManifold(p[k], new ceres::SubsetManifold(3, {2}));
      sum.fitted.push_back(std::string(name) + " eye rotation (yaw, pitch)");
    } else {
      sum.fitted.push_back(std::string(name) + " eye rotation (angle-axis)");
    }
    if (fit_positions) {
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<PriorCost, 3, 3>(new PriorCost{o.position_prior_m}), nullptr,
          delta[k]);
      sum.fitted.push_back(std::string(name) + " eye position offset (prior sigma " +
                           std::to_string(o.position_prior_m * 1000).substr(0, 4) + " mm)");
    } else {
      problem.SetParameterBlockConstant(delta[k]);
    }
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary cs;
  ceres::Solve(so, &problem, &cs);
  sum.ceres_report = cs.BriefReport();
  sum.iterations = static_cast<int>(cs.iterations.size());
  sum.converged = cs.termination_type == ceres::CONVERGENCE;

  Calibration& cal = result.calibration;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d aa = basis * Eigen::Vector3d(p[k][0], p[k][1], p[k][2]);
    cal.eyes[static_cast<std::size_t>(k)].rotation = Vec3d(aa.x(), aa.y(), aa.z());
    cal.eyes[static_cast<std::size_t>(k)].position_offset_m = Vec3d(delta[k][0], delta[k][1], delta[k][2]);
  }

  // Residuals after the fit, per target and eye; vergence depth per sample with both eyes.
  auto corrected = [&](const Obs& x, Vec3d* origin, Vec3d* dir) {
    const EyeCorrection& c = cal.eyes[static_cast<std::size_t>(x.eye)];
    *origin = x.origin + c.position_offset_m;
    *dir = Rotate(c.rotation, x.direction);
  };
  double fit_sq = 0, held_sq = 0, held_sum = 0;
  std::size_t fit_n = 0, held_n = 0;
  sum.targets.resize(targets.size());
  std::vector<std::array<double, 2>> acc(targets.size(), {0, 0}), acc_sq(targets.size(), {0, 0});
  std::vector<std::array<std::size_t, 2>> cnt(targets.size(), {0, 0});
  for (const Obs& x : obs) {
    Vec3d origin, dir;
    corrected(x, &origin, &dir);
    const double a = RadToDeg(AngleBetween(dir, x.target_head - origin));
    acc[x.target][static_cast<std::size_t>(x.eye)] += a;
    acc_sq[x.target][static_cast<std::size_t>(x.eye)] += a * a;
    ++cnt[x.target][static_cast<std::size_t>(x.eye)];
    if (targets[x.target].held_out) {
      held_sq += a * a, held_sum += a, ++held_n;
    } else {
      fit_sq += a * a, ++fit_n;
    }
  }
  // Pairs of both eyes at one sample, for the vergence depth.
  std::vector<std::vector<double>> raw_depth(targets.size()), true_depth(targets.size());
  for (std::size_t i = 0; i + 1 < obs.size(); ++i) {
    const Obs& l = obs[i];
    const Obs& r = obs[i + 1];
    if (l.eye != 0 || r.eye != 1 || l.sample != r.sample) continue;
    Vec3d lo, ld, ro, rd;
    corrected(l, &lo, &ld);
    corrected(r, &ro, &rd);
    VergenceOptions vo;
    vo.max_depth_m = 1e6;
    const VergenceEstimate v = Vergence(lo, ld, ro, rd, vo);
    if (!v.ok()) continue;
    raw_depth[l.target].push_back(v.depth_m);
    true_depth[l.target].push_back(glm::distance(l.target_head, 0.5 * (lo + ro)));
  }
  if (fit_depth) {
    double ab[2] = {1.0, 0.0};
    ceres::Problem dp;
    for (std::size_t ti = 0; ti < targets.size(); ++ti) {
      if (targets[ti].held_out) continue;
      for (std::size_t j = 0; j < raw_depth[ti].size(); ++j)
        dp.AddResidualBlock(new ceres::AutoDiffCostFunction<DepthCost, 1, 2>(
                                new DepthCost{raw_depth[ti][j], true_depth[ti][j]}),
                            new ceres::HuberLoss(0.05), ab);
    }
    if (dp.NumResidualBlocks() > 0) {
      ceres::Solver::Summary ds;
      ceres::Solve(so, &dp, &ds);
      cal.depth_alpha = ab[0], cal.depth_beta = ab[1], cal.has_depth_correction = true;
      sum.fitted.push_back("depth correction 1/Z' = alpha/Z + beta");
    } else {
      sum.frozen.push_back("depth correction: no sample with both eyes converging");
    }
  }
  for (std::size_t ti = 0; ti < targets.size(); ++ti) {
    TargetResidual& t = sum.targets[ti];
    t.name = targets[ti].name;
    t.held_out = targets[ti].held_out;
    t.samples = std::max(cnt[ti][0], cnt[ti][1]);
    for (std::size_t k = 0; k < 2; ++k)
      if (cnt[ti][k] > 0) {
        t.mean_deg[k] = acc[ti][k] / static_cast<double>(cnt[ti][k]);
        t.rms_deg[k] = std::sqrt(acc_sq[ti][k] / static_cast<double>(cnt[ti][k]));
      }
    std::vector<double> err;
    for (std::size_t j = 0; j < raw_depth[ti].size(); ++j)
      err.push_back(cal.CorrectDepth(raw_depth[ti][j]) - true_depth[ti][j]);
    t.depth_error_m = Median(err);
  }
  if (fit_n) sum.fit_rms_deg = std::sqrt(fit_sq / static_cast<double>(fit_n));
  if (sum.fit_rms_deg > CalibrationSummary::kSuspectFitRmsDeg) {
    char rms[32];
    std::snprintf(rms, sizeof rms, "%.1f", sum.fit_rms_deg);
    sum.warnings.push_back(std::string("the fit leaves ") + rms +
                           "° RMS, far more than a tracker's error after calibration (0.5–2°): check that the "
                           "targets are in the frame they are read in (" +
                           (poses.empty() ? "the head's: the recording has no head pose" : "the world's") +
                           ") and that their time spans are the looks at them");
  }
  if (held_n) {
    sum.held_out_rms_deg = std::sqrt(held_sq / static_cast<double>(held_n));
    sum.held_out_mean_deg = held_sum / static_cast<double>(held_n);
  }
  return result;
}

Status WriteCalibration(const Calibration& c, const std::string& path) {
  using nlohmann::json;
  auto eye = [](const EyeCorrection& e) {
    return json{{"rotation_deg", {RadToDeg(e.rotation.x), RadToDeg(e.rotation.y), RadToDeg(e.rotation.z)}},
                {"position_offset_m", {e.position_offset_m.x, e.position_offset_m.y, e.position_offset_m.z}}};
  };
  json j = {{"left", eye(c.eyes[0])}, {"right", eye(c.eyes[1])}};
  if (c.has_depth_correction) j["depth"] = {{"alpha", c.depth_alpha}, {"beta", c.depth_beta}};
  std::ofstream f(path);
  if (!f) return IoError(path + ": cannot write the calibration");
  f << j.dump(2) << "\n";
  f.close();
  if (!f) return IoError(path + ": write failed");
  return OkStatus();
}

Result<Calibration> ReadCalibration(const std::string& path) {
  using nlohmann::json;
  std::ifstream f(path);
  if (!f) return NotFound(path + ": cannot open the calibration file");
  json j = json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return ParseError(path + ": not a JSON object");
  Calibration c;
  auto vec = [&](const json& v, const std::string& key, Vec3d* out) -> Status {
    if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
      return ParseError(path + ": " + key + ": expected an array of three numbers");
    *out = Vec3d(v[0].get<double>(), v[1].get<double>(), v[2].get<double>());
    return OkStatus();
  };
  for (int k = 0; k < 2; ++k) {
    const char* name = k == 0 ? "left" : "right";
    if (!j.contains(name)) continue;
    const json& e = j[name];
    if (!e.is_object()) return ParseError(path + ": " + name + ": expected an object");
    EyeCorrection& ec = c.eyes[static_cast<std::size_t>(k)];
    for (const auto& [key, value] : e.items()) {
      if (key == "rotation_deg") {
        Vec3d deg;
        REGARD_RETURN_IF_ERROR(vec(value, std::string(name) + ".rotation_deg", &deg));
        ec.rotation = Vec3d(DegToRad(deg.x), DegToRad(deg.y), DegToRad(deg.z));
      } else if (key == "position_offset_m") {
        REGARD_RETURN_IF_ERROR(vec(value, std::string(name) + ".position_offset_m", &ec.position_offset_m));
      } else {
        return ParseError(path + ": " + name + "." + key +
                          ": unknown key (expected rotation_deg or position_offset_m)");
      }
    }
  }
  for (const auto& [key, value] : j.items())
    if (key != "left" && key != "right" && key != "depth")
      return ParseError(path + ": " + key + ": unknown key (expected left, right or depth)");
  if (j.contains("depth")) {
    const json& d = j["depth"];
    if (!d.is_object() || !d.contains("alpha") || !d.contains("beta") || !d["alpha"].is_number() ||
        !d["beta"].is_number())
      return ParseError(path + ": depth: expected {\"alpha\": number, \"beta\": number}");
    c.depth_alpha = d["alpha"].get<double>();
    c.depth_beta = d["beta"].get<double>();
    c.has_depth_correction = true;
  }
  return c;
}

Result<std::vector<CalibrationTarget>> ReadCalibrationTargets(const std::string& path, Timestamp start) {
  std::ifstream f(path);
  if (!f) return NotFound(path + ": cannot open the targets file");
  std::string line;
  if (!std::getline(f, line))
    return ParseError(path + ": empty (expected a header name,x,y,z,start_s,end_s[,held_out])");
  if (!line.empty() && line.back() == '\r') line.pop_back();
  if (line != "name,x,y,z,start_s,end_s" && line != "name,x,y,z,start_s,end_s,held_out")
    return ParseError(path + ":1: expected the header name,x,y,z,start_s,end_s[,held_out], got '" + line +
                      "'");
  const bool has_held = line.size() > 24;
  std::vector<CalibrationTarget> out;
  int no = 1;
  while (std::getline(f, line)) {
    ++no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    const std::size_t want = has_held ? 7 : 6;
    const std::string where = path + ":" + std::to_string(no) + ": ";
    if (cells.size() != want)
      return ParseError(where + "expected " + std::to_string(want) + " fields, got " +
                        std::to_string(cells.size()));
    double v[5];
    for (int k = 0; k < 5; ++k) {
      char* end = nullptr;
      v[k] = std::strtod(cells[static_cast<std::size_t>(k + 1)].c_str(), &end);
      if (cells[static_cast<std::size_t>(k + 1)].empty() || *end != '\0' || !std::isfinite(v[k]))
        return ParseError(where + "field " + std::to_string(k + 2) + ": expected a number, got '" +
                          cells[static_cast<std::size_t>(k + 1)] + "'");
    }
    if (!(v[4] > v[3])) return ParseError(where + "end_s must be after start_s");
    CalibrationTarget t;
    t.name = cells[0];
    t.position = Vec3d(v[0], v[1], v[2]);
    t.start = start + FromSeconds(v[3]);
    t.end = start + FromSeconds(v[4]);
    if (has_held) {
      if (cells[6] != "0" && cells[6] != "1")
        return ParseError(where + "held_out: expected 0 or 1, got '" + cells[6] + "'");
      t.held_out = cells[6] == "1";
    }
    out.push_back(t);
  }
  if (out.empty()) return ParseError(path + ": no targets");
  return out;
}

}  // namespace regard::gaze
