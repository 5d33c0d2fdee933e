#include "regard/gaze/vergence.h"

#include <algorithm>
#include <cmath>

namespace regard::gaze {

const char* ToString(DepthStatus s) {
  switch (s) {
    case DepthStatus::kOk:
      return "ok";
    case DepthStatus::kInvalid:
      return "invalid";
    case DepthStatus::kParallel:
      return "parallel";
    case DepthStatus::kDivergent:
      return "divergent";
    case DepthStatus::kBehind:
      return "behind";
    case DepthStatus::kTooFar:
      return "too far";
  }
  return "unknown";
}

PorStatus PorStatusOf(DepthStatus s) {
  switch (s) {
    case DepthStatus::kOk:
      return PorStatus::kVergence;
    case DepthStatus::kInvalid:
      return PorStatus::kInvalid;
    case DepthStatus::kParallel:
      return PorStatus::kParallel;
    case DepthStatus::kDivergent:
      return PorStatus::kDivergent;
    case DepthStatus::kBehind:
      return PorStatus::kBehind;
    case DepthStatus::kTooFar:
      return PorStatus::kTooFar;
  }
  return PorStatus::kInvalid;
}

std::string VergenceOptions::Check() const {
  if (!(max_depth_m > 0)) return "max_depth_m: must be > 0";
  if (!(min_vergence_deg >= 0)) return "min_vergence_deg: must be >= 0";
  if (!(precision_deg >= 0)) return "precision_deg: must be >= 0";
  return "";
}

VergenceEstimate Vergence(const Vec3d& ol, const Vec3d& dl_in, const Vec3d& orr, const Vec3d& dr_in,
                          const VergenceOptions& o) {
  VergenceEstimate e;
  if (!IsFinite(ol) || !IsFinite(orr) || !IsFinite(dl_in) || !IsFinite(dr_in)) return e;
  const double nl = glm::length(dl_in), nr = glm::length(dr_in);
  const Vec3d b = orr - ol;
  e.baseline_m = glm::length(b);
  if (!(nl > 0) || !(nr > 0) || !(e.baseline_m > 0)) return e;
  Vec3d dl = dl_in / nl, dr = dr_in / nr;
  const Vec3d mid = 0.5 * (ol + orr);
  if (o.method == VergenceMethod::kProjection) {
    const Vec3d c = glm::normalize(dl + dr);
    const Vec3d n = glm::cross(b, c);
    const double nn = glm::length(n);
    if (nn > 0) {
      const Vec3d u = n / nn;
      dl = dl - glm::dot(dl, u) * u, dr = dr - glm::dot(dr, u) * u;
      const double a = glm::length(dl), d = glm::length(dr);
      if (!(a > 0) || !(d > 0)) {
        e.status = DepthStatus::kParallel;
        return e;
      }
      dl /= a, dr /= d;
    }
  }
  // Closest points ol + s·dl and orr + t·dr of the two lines (unit directions, k = dl·dr,
  // w = ol - orr): s = (k·(dr·w) - dl·w) / (1 - k²), t = (dr·w - k·(dl·w)) / (1 - k²).
  const double k = glm::dot(dl, dr);
  // The angle between the rays, 2·asin(|dl - dr| / 2): its series x + x³/24 is within 1e-5 of it
  // below 0.2 rad (11°), where nearly all vergence angles lie; acos above.
  const double x = glm::length(dl - dr);
  e.vergence_deg = RadToDeg(x < 0.2 ? x + x * x * x / 24.0 : std::acos(std::clamp(k, -1.0, 1.0)));
  const double denom = 1.0 - k * k;
  if (e.vergence_deg < o.min_vergence_deg || denom <= 0) {
    e.status = DepthStatus::kParallel;
    return e;
  }
  const Vec3d w = ol - orr;
  const double p = glm::dot(dl, w), q = glm::dot(dr, w);
  const double s = (k * q - p) / denom, t = (q - k * p) / denom;
  if (s <= 0 && t <= 0) {
    e.status = DepthStatus::kDivergent;
    return e;
  }
  if (s <= 0 || t <= 0) {
    e.status = DepthStatus::kBehind;
    return e;
  }
  e.point = 0.5 * ((ol + s * dl) + (orr + t * dr));
  e.depth_m = glm::distance(e.point, mid);
  e.depth_sigma_m = e.depth_m * e.depth_m * std::sqrt(2.0) * DegToRad(o.precision_deg) / e.baseline_m;
  if (e.depth_m > o.max_depth_m) {
    e.status = DepthStatus::kTooFar;
    e.point = Vec3d(kNaN);
    e.depth_m = e.depth_sigma_m = kNaN;
    return e;
  }
  e.status = DepthStatus::kOk;
  return e;
}

}  // namespace regard::gaze
