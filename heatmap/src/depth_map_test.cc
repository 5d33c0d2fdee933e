#include "depth_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <vector>

#include "regard/scene/shapes.h"

namespace regard::heatmap::internal {
namespace {

// A wall 2 m ahead, a 10 cm square 0.5 m in front of it and a 1 cm pole nearer still, both across
// part of the cone an eye at the origin sees around a point on the wall: depth edges, an occluder
// a few pixels wide and smooth cells.
struct Wall {
  scene::Scene scene;
  std::optional<scene::RayCaster> caster;
  Wall() {
    scene::AddNode(&scene, scene::Rectangle(4, 4), "wall", Vec3d(0, 0, -2));
    scene::AddNode(&scene, scene::Rectangle(0.1, 0.1), "square", Vec3d(0.05, 0.04, -1.5));
    scene::AddNode(&scene, scene::Rectangle(0.01, 1), "pole", Vec3d(-0.03, 0, -1.2));
    auto rc = scene::RayCaster::Create(scene);
    caster.emplace(std::move(*rc));
  }
};

// What the map must hold, worked out from every pixel's own ray: lattice points (every 4th pixel
// and the last) as cast; a pixel of a cell whose corners disagree as cast; the rest filled in from
// the corners of a cell that holds it: bilinear (where some corners meet nothing within range,
// they count at `far`, and the others must lie no nearer than `near`, the support's near side),
// or `far` in a cell whose corners all meet nothing.
struct Reference {
  std::vector<float> depth;
  std::size_t rays = 0;  // lattice points and the pixels of mixed cells
  std::size_t open = 0, mixed = 0;
};

Reference Expected(const DepthMap& m, const scene::RayCaster& caster, double far, double near, int stride) {
  const int n = m.n;
  std::vector<Vec3f> dirs;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double a = (2.0 * (i + 0.5) / n - 1) * m.tan_half, b = (2.0 * (j + 0.5) / n - 1) * m.tan_half;
      dirs.push_back(Vec3f(glm::normalize(m.axis + a * m.right + b * m.up)));
    }
  std::vector<float> cast(dirs.size());
  caster.Distances(m.eye, dirs.data(), dirs.size(), far, cast.data());
  std::vector<int> at;
  for (int k = 0; k < n - 1; k += stride) at.push_back(k);
  at.push_back(n - 1);
  auto px = [&](int i, int j) { return static_cast<std::size_t>(j) * n + i; };
  Reference r;
  r.depth.assign(cast.size(), -1.0f);
  std::vector<char> must_cast(cast.size(), 0);
  for (int jj : at)
    for (int ii : at) must_cast[px(ii, jj)] = 1;
  const auto ffar = static_cast<float>(far);
  const double footprint = 2 * m.tan_half / n;
  for (std::size_t b = 0; b + 1 < at.size(); ++b)
    for (std::size_t a = 0; a + 1 < at.size(); ++a) {
      const int i0 = at[a], i1 = at[a + 1], j0 = at[b], j1 = at[b + 1];
      // Corners 00, 10, 01, 11.
      const float d[4] = {cast[px(i0, j0)], cast[px(i1, j0)], cast[px(i0, j1)], cast[px(i1, j1)]};
      std::vector<int> open, hit;
      for (int k = 0; k < 4; ++k) (d[k] >= ffar ? open : hit).push_back(k);
      float lo = 1e30f, hi = -1e30f;
      for (int k : hit) lo = std::min(lo, d[k]), hi = std::max(hi, d[k]);
      const bool empty = hit.empty();
      const bool surface = !empty && hi - lo <= static_cast<float>(3 * stride * footprint * lo) &&
                           (open.empty() || lo >= static_cast<float>(near));
      r.mixed += !empty && !surface;
      r.open += surface && !open.empty();
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) {
          if (!empty && !surface) {
            must_cast[px(i, j)] = 1;
            continue;
          }
          const float u = static_cast<float>(i - i0) / static_cast<float>(i1 - i0),
                      v = static_cast<float>(j - j0) / static_cast<float>(j1 - j0);
          r.depth[px(i, j)] =
              empty ? ffar : (1 - v) * ((1 - u) * d[0] + u * d[1]) + v * ((1 - u) * d[2] + u * d[3]);
        }
    }
  for (std::size_t k = 0; k < cast.size(); ++k)
    if (must_cast[k]) r.depth[k] = cast[k], ++r.rays;
  return r;
}

TEST(DepthMap, EveryPixelReadHoldsWhatTheWholeMapCastAtOnceWould) {
  // Looked at on the wall (everything within range), and at the square's edge, where the wall
  // lies beyond the range and the square's silhouette makes open cells.
  const Wall w;
  std::mt19937 rng(3);
  for (const Vec3d p : {Vec3d(0.02, 0.01, -2), Vec3d(0.0, 0.03, -1.5)}) {
    const Vec3d eye(0.0);
    const double reach = 0.12, far = glm::distance(eye, p) + reach + 1e-3;
    for (int stride : {4, 3, 1}) {
      SCOPED_TRACE(testing::Message() << "p.z " << p.z << " stride " << stride);
      DepthMap m;
      ASSERT_TRUE(m.Build(*w.caster, eye, p, reach, 64, stride));
      const Reference want = Expected(m, *w.caster, far, glm::distance(eye, p) - reach, stride);
      // The scene has cells of every kind.
      const std::set<float> depths(want.depth.begin(), want.depth.end());
      ASSERT_GT(depths.size(), 100u);
      if (stride > 1) {
        EXPECT_GT(want.mixed + want.open, 0u);
        EXPECT_EQ(want.open > 0, p.z > -1.9);
      }
      // The left third of the map in a random order: fewer rays than the whole map, the same values.
      std::vector<int> order(64 * 64);
      std::iota(order.begin(), order.end(), 0);
      std::shuffle(order.begin(), order.end(), rng);
      for (const int q : order) {
        if (q % 64 >= 20) continue;
        ASSERT_NEAR(m.At(q % 64, q / 64), want.depth[static_cast<std::size_t>(q)], 1e-6f)
            << q % 64 << " " << q / 64;
      }
      const std::size_t half_rays = m.rays;
      if (stride > 1) {
        EXPECT_LT(half_rays, want.rays);
      }
      // Then all of them, twice: what was read keeps its value, and no pixel is cast twice.
      for (int pass = 0; pass < 2; ++pass)
        for (int q : order)
          ASSERT_NEAR(m.AtPixel(q), want.depth[static_cast<std::size_t>(q)], 1e-6f)
              << q % 64 << " " << q / 64;
      EXPECT_EQ(m.rays, want.rays);
      if (stride == 4) {
        EXPECT_LT(want.rays, 64u * 64u / 2);
      }
      if (stride == 1) {
        EXPECT_EQ(want.rays, 64u * 64u);
      }
    }
  }
}

TEST(DepthMap, OnlyTheCellsReadAreCast) {
  // One pixel on the wall, far from every edge: its lattice group (4 × 4 points) and nothing else.
  const Wall w;
  DepthMap m;
  ASSERT_TRUE(m.Build(*w.caster, Vec3d(0.0), Vec3d(0.02, 0.01, -2), 0.12, 64, 4));
  EXPECT_EQ(m.rays, 0u);
  const float d = m.At(2, 2);
  EXPECT_NEAR(d, 2.0f, 0.05f);
  EXPECT_EQ(m.rays, 16u);
  // The same smooth cell, filled in between its corners: no ray.
  const float lo = std::min(m.At(0, 0), m.At(4, 4)), hi = std::max(m.At(0, 0), m.At(4, 4));
  EXPECT_GE(m.At(3, 1), std::min({lo, m.At(4, 0), m.At(0, 4)}));
  EXPECT_LE(m.At(3, 1), std::max({hi, m.At(4, 0), m.At(0, 4)}));
  EXPECT_EQ(m.rays, 16u);
  // An eye inside the support has no cone.
  EXPECT_FALSE(m.Build(*w.caster, Vec3d(0.0), Vec3d(0, 0, -0.1), 0.12, 64, 4));
}

}  // namespace
}  // namespace regard::heatmap::internal
