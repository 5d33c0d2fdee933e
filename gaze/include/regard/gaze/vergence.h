// The 3D point of regard from binocular vergence: where the two eyes' rays come closest.
//
// Two estimators:
//  - midpoint: the middle of the shortest segment between the two rays. Vertical noise makes the
//    rays skew, and the closest approach of skew rays lies nearer the eyes than where they aim
//    (a bias toward the viewer that grows with distance);
//  - projection (default): both directions are first projected onto the plane spanned by the
//    baseline (left eye to right eye) and the cyclopean direction (the mean of the two), where the
//    rays always meet; the vertical disagreement no longer pulls the point closer.
// Depth error grows with the square of distance: σZ ≈ Z² · σγ / IPD, with σγ the noise of the
// vergence angle (√2 × the per-eye angular precision). Rays that are parallel, diverge, meet behind
// an eye or beyond `max_depth_m` are flagged with a reason; no negative or huge depth comes out.
#pragma once

#include <cstdint>
#include <string>

#include "regard/core/geometry.h"
#include "regard/core/viewing_event.h"

namespace regard::gaze {

enum class VergenceMethod : std::uint8_t { kMidpoint, kProjection };

enum class DepthStatus : std::uint8_t {
  kOk,
  kInvalid,    // an eye's origin or direction is missing or not finite
  kParallel,   // the rays' vergence angle is below min_vergence_deg
  kDivergent,  // the rays meet behind the eyes (they diverge)
  kBehind,     // they meet behind one eye only
  kTooFar,     // beyond max_depth_m
};
const char* ToString(DepthStatus s);
// The point-of-regard status of a failed estimate (kParallel → PorStatus::kParallel, …; kOk, which
// is no failure, → PorStatus::kVergence).
PorStatus PorStatusOf(DepthStatus s);

struct VergenceOptions {
  VergenceMethod method = VergenceMethod::kProjection;
  double max_depth_m = 10.0;       // farther estimates are flagged kTooFar
  double min_vergence_deg = 0.01;  // smaller vergence angles are flagged kParallel (~360 m at 63 mm)
  double precision_deg = 0.5;      // per-eye angular precision (1 σ), for depth_sigma_m
  std::string Check() const;       // "" or "field: rule"
};

struct VergenceEstimate {
  DepthStatus status = DepthStatus::kInvalid;
  Vec3d point{kNaN};            // the point of regard, in the frame of the inputs (metres)
  double depth_m = kNaN;        // distance from the midpoint of the eyes to `point`
  double depth_sigma_m = kNaN;  // 1 σ from precision_deg and the baseline: Z² · √2 σ / IPD
  double vergence_deg = kNaN;   // the angle between the (projected) rays
  double baseline_m = kNaN;     // the distance between the eyes (IPD)
  bool ok() const { return status == DepthStatus::kOk; }
};

// Both eyes' origins and unit directions in one frame (head or world).
VergenceEstimate Vergence(const Vec3d& left_origin, const Vec3d& left_direction, const Vec3d& right_origin,
                          const Vec3d& right_direction, const VergenceOptions& options = {});

}  // namespace regard::gaze
