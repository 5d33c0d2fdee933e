// sRGB's transfer function, for colours computed in linear light and written as 8-bit pictures.
#pragma once

#include <algorithm>
#include <cmath>

namespace regard::heatmap::internal {

// Linear light in [0, 1] (clamped) to the sRGB-encoded value in [0, 1].
inline double EncodeSrgb(double linear) {
  const double l = std::clamp(linear, 0.0, 1.0);
  return l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
}

// The grey surface legends blend a map over (linear light): what a heat map lies on in a render.
constexpr double kLegendGrey = 0.45;

}  // namespace regard::heatmap::internal
