// The attention model of Pfeiffer & Memili (ETRA 2016): each viewing event spreads its duration
// over the surface around its 3D point of regard p as a Gaussian in 3D,
//   A(x) = d · exp(−|x − p|² / (2σ²)),  σ = |p − eye| · tan θ,
// so that a look from farther away covers more surface (the flashlight effect: θ = 1° gives 8.7 mm at
// 0.5 m, 17.5 mm at 1 m), cut off at k·σ. The angular (cone) kernel of the older projected maps,
//   A(x) = d · exp(−α² / (2θ²)),  α = the angle at the eye between x and p,
// is kept for comparison: it ignores depth, so it paints the background behind a near object too.
// Optionally (along_depth) the Gaussian is stretched along the line of sight by the event's depth
// uncertainty.
#pragma once

#include <cstdint>
#include <string>

namespace regard::heatmap {

enum class Kernel : std::uint8_t { kGaussian3d, kCone };
// "gaussian" (the 3D Gaussian, the paper's) or "cone"; false for a name that is neither.
bool ParseKernel(const std::string& name, Kernel* out);

struct AttentionModel {
  Kernel kernel = Kernel::kGaussian3d;
  double theta_deg = 1.0;      // the angular radius (1 σ) of the spread
  double cutoff_sigmas = 3.0;  // k: nothing beyond k·σ (3: the Gaussian's 2D mass beyond is e^(−4.5) = 1.1 %)
  // Where an event's depth is uncertain (a vergence estimate with depth_sigma_m), spread it along the
  // line of sight g as well: σ∥² = σ² + σ_depth², so that
  //   A(x) = d · exp(−(|Δ|² − (1 − σ²/σ∥²) (Δ·g)²) / (2σ²)),  Δ = x − p,
  // an ellipsoid k·σ∥ long along g and k·σ wide across it. Events without a depth σ stay isotropic.
  bool along_depth = false;
  std::string Check() const;  // "" or "field: rule"

  // The share of a 2D Gaussian's mass that the cut-off drops: exp(−k²/2).
  double DroppedMass() const;
};

}  // namespace regard::heatmap
