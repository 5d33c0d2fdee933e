// What every baker takes from a viewing event (internal to heatmap/): the eyes in the world, the
// point of regard, and the Gaussian's widths and reach there (attention.h has the model).
#pragma once

#include <cmath>

#include "regard/core/viewing_event.h"
#include "regard/heatmap/attention.h"

namespace regard::heatmap::internal {

// Fixations, pursuits and dwell samples with a point of regard and a head pose; not saccades,
// their oscillations or blinks.
inline bool Bakeable(const ViewingEvent& e) {
  return IsLook(e.type) && e.point_of_regard && e.world_from_head;
}

struct EventKernel {
  Vec3d p{0.0};  // the point of regard, world
  Vec3d eyes[2] = {Vec3d(0.0), Vec3d(0.0)};
  int n_eyes = 0;          // 2, or 1 (one eye's origin, or the head's origin without eyes)
  Vec3d centre{0.0};       // between the eyes
  Vec3d gaze{0.0};         // unit, from centre to p
  double dist = 0;         // |p − centre|
  double sigma = 0;        // across the line of sight: dist · tan θ
  double sigma_along = 0;  // along it: √(σ² + σ_depth²) with along_depth, else σ
  double along_coef = 0;   // 1 − σ²/σ∥²
  double reach = 0;        // the support's radius, k · σ∥
};

// False where the point of regard lies at the eyes (nothing to spread). `e` must be Bakeable.
inline bool KernelOf(const ViewingEvent& e, const AttentionModel& model, EventKernel* k) {
  k->p = *e.point_of_regard;
  k->n_eyes = 0;
  for (int i = 0; i < 2; ++i)
    if (IsFinite(e.eye_origin[static_cast<std::size_t>(i)]))
      k->eyes[k->n_eyes++] = *e.world_from_head * e.eye_origin[static_cast<std::size_t>(i)];
  if (k->n_eyes == 0) k->eyes[k->n_eyes++] = e.world_from_head->translation;
  k->centre = k->n_eyes == 2 ? 0.5 * (k->eyes[0] + k->eyes[1]) : k->eyes[0];
  k->dist = glm::distance(k->p, k->centre);
  if (!(k->dist > 0)) return false;
  k->gaze = (k->p - k->centre) / k->dist;
  k->sigma = k->dist * std::tan(DegToRad(model.theta_deg));
  k->sigma_along = model.along_depth && e.depth_sigma_m > 0 && std::isfinite(e.depth_sigma_m)
                       ? std::sqrt(k->sigma * k->sigma + e.depth_sigma_m * e.depth_sigma_m)
                       : k->sigma;
  k->along_coef = 1 - (k->sigma * k->sigma) / (k->sigma_along * k->sigma_along);
  k->reach = model.cutoff_sigmas * k->sigma_along;
  return true;
}

}  // namespace regard::heatmap::internal
