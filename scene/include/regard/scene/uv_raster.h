// Rasterizing a triangle in texture space: which texel centres it covers, with the barycentric
// weights of each centre. The top-left fill rule makes two triangles that share an edge cover each
// texel along it once, so a mesh's UV layout is covered without gaps or double counts. Used by the
// UV check and by the Attention Texture bakers (which need the surface point behind each texel).
#pragma once

#include <algorithm>
#include <cmath>

#include "regard/core/geometry.h"

namespace regard::scene {

inline double Cross2(const Vec2d& a, const Vec2d& b) { return a.x * b.y - a.y * b.x; }

// Calls f(x, y, w) for each texel (x, y) of a res × res raster whose centre (x + 0.5, y + 0.5) lies
// in the triangle (a, b, c), given in texel units; w are the centre's barycentric weights of a, b, c.
template <typename F>
void RasterizeTriangle(const Vec2d& a, const Vec2d& b, const Vec2d& c, int res, F f) {
  const double area = Cross2(b - a, c - a);
  if (area == 0 || !std::isfinite(area)) return;
  // Counter-clockwise order for the edge tests; weights stay those of a, b, c.
  const bool flip = area < 0;
  const Vec2d v[3] = {a, flip ? c : b, flip ? b : c};
  auto top_left = [](const Vec2d& p, const Vec2d& q) {
    const Vec2d d = q - p;
    return d.y < 0 || (d.y == 0 && d.x > 0);
  };
  bool bias[3];
  for (int e = 0; e < 3; ++e) bias[e] = top_left(v[e], v[(e + 1) % 3]);
  // The pixel range, clamped in double first: UVs far outside [0, 1] (1e14 in a stranger's file)
  // do not fit an int.
  const double top = static_cast<double>(res);
  auto first = [&](double lo) { return static_cast<int>(std::clamp(std::floor(lo - 0.5), 0.0, top)); };
  auto last = [&](double hi) { return static_cast<int>(std::clamp(std::ceil(hi - 0.5), -1.0, top - 1)); };
  const int x0 = first(std::min({a.x, b.x, c.x})), x1 = last(std::max({a.x, b.x, c.x}));
  const int y0 = first(std::min({a.y, b.y, c.y})), y1 = last(std::max({a.y, b.y, c.y}));
  const double inv = 1.0 / std::abs(area);
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const Vec2d p(x + 0.5, y + 0.5);
      double w[3];
      bool in = true;
      for (int e = 0; e < 3 && in; ++e) {
        w[e] = Cross2(v[(e + 1) % 3] - v[e], p - v[e]);
        in = w[e] > 0 || (w[e] == 0 && bias[e]);
      }
      if (!in) continue;
      // w[e] is twice the area opposite vertex (e + 2) % 3 of the ordered triangle.
      const double wa = w[1] * inv, wb_ordered = w[2] * inv, wc_ordered = w[0] * inv;
      f(x, y, flip ? Vec3d(wa, wc_ordered, wb_ordered) : Vec3d(wa, wb_ordered, wc_ordered));
    }
}

}  // namespace regard::scene
