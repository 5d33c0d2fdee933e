#include "block_kernel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/heatmap/texture.h"
#include "texture_blocks.h"

namespace regard::heatmap::internal {
namespace {

TEST(ExpNeg, MatchesTheExponentialWithin2e7Relative) {
  EXPECT_EQ(ExpNeg(0.0f), 1.0f);
  double worst = 0;
  for (int i = 0; i <= 200'000; ++i) {
    const float t = 20.0f * static_cast<float>(i) / 200'000.0f;
    const double want = std::exp(-static_cast<double>(t));
    worst = std::max(worst, std::abs(ExpNeg(t) - want) / want);
  }
  EXPECT_LT(worst, 2e-7);
  // Beyond t = 80, e^(−80): no underflow into garbage exponent bits.
  EXPECT_NEAR(ExpNeg(1e6f) / std::exp(-80.0), 1.0, 1e-6);
}

// 64 points scattered about a point of regard, and a stretched Gaussian (a node scaled unevenly,
// a depth uncertainty along a slanted line of sight), or with `round` a node scaled evenly (by
// √1.3) and the isotropic kernel, flagged as such for the shorter form of r².
struct Block {
  std::vector<float> x, y, z;
  Gaussian g{};
};

Block MakeBlock(unsigned seed, bool round) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.03f, 0.03f);
  Block b;
  for (int i = 0; i < kBlockTexels; ++i) {
    b.x.push_back(0.2f + u(rng)), b.y.push_back(-0.1f + u(rng)), b.z.push_back(1.0f + u(rng));
  }
  b.g.px = 0.2f, b.g.py = -0.1f, b.g.pz = 1.0f;
  b.g.gxx = 1.2f, b.g.gyy = 0.9f, b.g.gzz = 1.0f, b.g.gxy = 0.2f, b.g.gxz = -0.1f, b.g.gyz = 0.05f;
  b.g.hx = 0.6f, b.g.hy = 0.0f, b.g.hz = 0.8f, b.g.coef = 0.3f;
  if (round) {
    b.g.gxx = b.g.gyy = b.g.gzz = 1.3f;
    b.g.gxy = b.g.gxz = b.g.gyz = b.g.coef = 0.0f;
    b.g.round = true;
  }
  const double sigma = 0.012;
  b.g.cut2 = static_cast<float>(9 * sigma * sigma);
  b.g.inv2s2 = static_cast<float>(1 / (2 * sigma * sigma));
  return b;
}

TEST(GaussianWeights, EveryBuildMatchesTheClosedFormInDouble) {
  const std::vector<Isa> builds = SupportedIsas();
  ASSERT_NE(std::find(builds.begin(), builds.end(), BestIsa()), builds.end());
  for (unsigned seed = 1; seed <= 40; ++seed) {
    const Block b = MakeBlock(seed, seed > 20);
    SCOPED_TRACE(b.g.round ? "round" : "stretched");
    const Gaussian& g = b.g;
    int want_in = 0;
    std::vector<double> want(kBlockTexels, 0.0);
    std::vector<bool> near_cut(kBlockTexels, false);
    for (int i = 0; i < kBlockTexels; ++i) {
      const double dx = b.x[i] - g.px, dy = b.y[i] - g.py, dz = b.z[i] - g.pz;
      const double along = g.hx * dx + g.hy * dy + g.hz * dz;
      const double r2 = g.gxx * dx * dx + g.gyy * dy * dy + g.gzz * dz * dz + g.gxy * dx * dy +
                        g.gxz * dx * dz + g.gyz * dy * dz - g.coef * along * along;
      // Points within round-off of the cut may fall either side of it: keep them out of the test.
      if (std::abs(r2 - g.cut2) < 1e-5 * g.cut2) {
        near_cut[i] = true;
        continue;
      }
      if (r2 <= g.cut2) ++want_in, want[i] = std::exp(-r2 * g.inv2s2);
    }
    ASSERT_GT(want_in, 0);
    ASSERT_LT(want_in, kBlockTexels);
    for (Isa isa : builds) {
      SCOPED_TRACE(ToString(isa));
      std::vector<float> w(kBlockTexels, -1.0f);
      const std::uint64_t in = GaussianWeights(b.x.data(), b.y.data(), b.z.data(), g, w.data(), isa);
      for (int i = 0; i < kBlockTexels; ++i) {
        if (near_cut[i]) continue;
        EXPECT_EQ(in >> i & 1, want[i] > 0 ? 1u : 0u) << i;
        if (want[i] == 0) {
          EXPECT_EQ(w[i], 0.0f) << i;
        } else {
          EXPECT_NEAR(w[i] / want[i], 1.0, 1e-5) << i;
        }
      }
      // A slot no chart covers (NaN point): weight 0, outside the mask.
      Block gap = b;
      const int hole = static_cast<int>(seed % kBlockTexels);
      gap.x[hole] = gap.y[hole] = gap.z[hole] = std::numeric_limits<float>::quiet_NaN();
      std::vector<float> wg(kBlockTexels, -1.0f);
      const std::uint64_t in_gap =
          GaussianWeights(gap.x.data(), gap.y.data(), gap.z.data(), g, wg.data(), isa);
      EXPECT_EQ(wg[hole], 0.0f);
      EXPECT_EQ(in_gap, in & ~(std::uint64_t{1} << hole));
      std::vector<double> out(kBlockTexels, 1.0);
      AddScaled(w.data(), 0.25, out.data(), isa);
      for (int i = 0; i < kBlockTexels; ++i) EXPECT_DOUBLE_EQ(out[i], 1.0 + 0.25 * static_cast<double>(w[i]));
    }
  }
}

TEST(ShadowLookups, EveryBuildFindsThePixelDistanceAndBiasOfTheClosedForm) {
  // The map frame is the node's (B = I, c = 0), the eye at the origin looking along +z through a
  // 64² map of half-angle atan 0.1. Points at 0.5–2 m inside the cone; a quarter turned away from
  // the eye, a few behind it; the rest tilted up to 80° from the line of sight.
  const std::vector<Isa> builds = SupportedIsas();
  ShadowEye m{};
  m.b[0] = m.b[4] = m.b[8] = 1.0f;
  const double tan_half = 0.1;
  m.n = 64;
  m.to_px = static_cast<float>(0.5 * m.n / tan_half);
  m.half_n = 0.5f * static_cast<float>(m.n);
  m.footprint = static_cast<float>(2 * tan_half / m.n);
  m.flip = 1.0f;
  m.scale = 1.0f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1), depth(0.5, 2.0), tilt(0, 1.4);
  int checked = 0, away = 0;
  for (int round = 0; round < 20; ++round) {
    std::vector<float> x(kBlockTexels), y(kBlockTexels), z(kBlockTexels), nx(kBlockTexels), ny(kBlockTexels),
        nz(kBlockTexels);
    std::vector<std::int32_t> want_px(kBlockTexels);
    std::vector<double> want_r(kBlockTexels), want_bias(kBlockTexels);
    for (int i = 0; i < kBlockTexels; ++i) {
      const double d = depth(rng), px = u(rng) * tan_half * d, py = u(rng) * tan_half * d;
      const double pz = i % 16 == 5 ? -d : d;  // some behind the eye
      // The normal: toward the eye, tilted by up to 80° about the x axis; a quarter flipped away.
      const double t = tilt(rng);
      Vec3d n = glm::normalize(-Vec3d(px, py, pz)) * std::cos(t) + Vec3d(1, 0, 0) * std::sin(t);
      if (i % 4 == 1) n = -n;
      x[i] = static_cast<float>(px), y[i] = static_cast<float>(py), z[i] = static_cast<float>(pz);
      nx[i] = static_cast<float>(n.x), ny[i] = static_cast<float>(n.y), nz[i] = static_cast<float>(n.z);
      const Vec3d p(x[i], y[i], z[i]);
      const double facing = glm::dot(Vec3d(nx[i], ny[i], nz[i]), -p), r = glm::length(p);
      const double a = std::max(facing, 0.03 * r), slant = (r * r - a * a) / (a * r);
      want_r[i] = r;
      want_bias[i] = r * (1e-4 + (2 * tan_half / 64) * (0.5 + slant));
      const double fi = p.x / p.z * m.to_px + 32, fj = p.y / p.z * m.to_px + 32;
      // Within round-off of a pixel's edge either pixel will do: leave those out.
      const bool edge = std::abs(fi - std::round(fi)) < 1e-4 || std::abs(fj - std::round(fj)) < 1e-4;
      want_px[i] = facing <= 0 || p.z <= 0 ? -1
                   : edge                  ? -2
                          : static_cast<std::int32_t>(std::clamp(std::floor(fj), 0.0, 63.0) * 64 +
                                                      std::clamp(std::floor(fi), 0.0, 63.0));
    }
    for (Isa isa : builds) {
      SCOPED_TRACE(ToString(isa));
      std::vector<std::int32_t> pixel(kBlockTexels, -3);
      std::vector<float> r(kBlockTexels), bias(kBlockTexels);
      ShadowLookups(x.data(), y.data(), z.data(), nx.data(), ny.data(), nz.data(), m, pixel.data(), r.data(),
                    bias.data(), isa);
      for (int i = 0; i < kBlockTexels; ++i) {
        if (want_px[i] == -2) continue;
        EXPECT_EQ(pixel[i], want_px[i]) << i;
        if (want_px[i] == -1) {
          ++away;
          continue;
        }
        ++checked;
        EXPECT_NEAR(r[i] / want_r[i], 1.0, 1e-6) << i;
        EXPECT_NEAR(bias[i] / want_bias[i], 1.0, 1e-4) << i;
        // The single-point form gives the same.
        float r1, b1;
        EXPECT_EQ(ShadowPoint(m, x[i], y[i], z[i], nx[i], ny[i], nz[i], &r1, &b1), pixel[i]);
        EXPECT_NEAR(b1 / bias[i], 1.0, 1e-5);
      }
    }
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(away, 400);
}

TEST(FacingMask, EveryBuildMarksThePointsThatFaceTheEye) {
  // Points in a 0.4 m box about the origin with random unit normals (a tenth of the slots NaN, as
  // where no chart covers a texel), the eye 1 m away, in a mirroring node (flip −1) and not; the
  // closed form in double decides each point, except within 1e-5 of grazing, where rounding may.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int facing = 0, away = 0;
  for (int round = 0; round < 40; ++round) {
    ShadowEye m{};
    m.e[0] = 0.3f, m.e[1] = -0.2f, m.e[2] = 1.0f;
    m.flip = round % 2 ? -1.0f : 1.0f;
    std::vector<float> x(kBlockTexels), y(kBlockTexels), z(kBlockTexels), nx(kBlockTexels), ny(kBlockTexels),
        nz(kBlockTexels);
    std::uint64_t want = 0, loose = 0;
    for (int i = 0; i < kBlockTexels; ++i) {
      const Vec3d p(0.2 * u(rng), 0.2 * u(rng), 0.2 * u(rng));
      const Vec3d n = glm::normalize(Vec3d(u(rng), u(rng), u(rng)));
      x[i] = static_cast<float>(p.x), y[i] = static_cast<float>(p.y), z[i] = static_cast<float>(p.z);
      nx[i] = static_cast<float>(n.x), ny[i] = static_cast<float>(n.y), nz[i] = static_cast<float>(n.z);
      if (u(rng) < -0.8) {
        x[i] = nx[i] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const double f = m.flip * glm::dot(Vec3d(nx[i], ny[i], nz[i]),
                                         Vec3d(m.e[0], m.e[1], m.e[2]) - Vec3d(x[i], y[i], z[i]));
      want |= std::uint64_t{f > 0} << i;
      loose |= std::uint64_t{std::abs(f) < 1e-5} << i;
      (f > 0 ? facing : away) += 1;
    }
    for (Isa isa : SupportedIsas())
      EXPECT_EQ(FacingMask(x.data(), y.data(), z.data(), nx.data(), ny.data(), nz.data(), m, isa) & ~loose,
                want & ~loose)
          << ToString(isa) << " round " << round;
  }
  EXPECT_GT(facing, 1000);
  EXPECT_GT(away, 1000);
}

TEST(DiscPixels, EveryBuildListsThePixelsOfTheDiscBelowTheLimitOrUnknownInRowOrder) {
  // A 64² map of depths 1 … 3 with a fifth of its pixels not known yet (NaN); discs of every size
  // the block test uses (up to 17 × 17 pixels), at the map's corners and edges too.
  constexpr int n = 64;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> depth(1.0f, 3.0f), unit(0.0f, 1.0f);
  std::vector<float> map(n * n);
  for (float& d : map) d = unit(rng) < 0.2f ? std::numeric_limits<float>::quiet_NaN() : depth(rng);
  int cases = 0, listed_any = 0, full_width = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const float u = -2.0f + 68.0f * unit(rng), v = -2.0f + 68.0f * unit(rng), disc = 8.5f * unit(rng);
    const float limit = depth(rng);
    const int i0 = std::max(0, static_cast<int>(std::ceil(u - disc - 0.5f))),
              i1 = std::min(n - 1, static_cast<int>(std::floor(u + disc - 0.5f))),
              j0 = std::max(0, static_cast<int>(std::ceil(v - disc - 0.5f))),
              j1 = std::min(n - 1, static_cast<int>(std::floor(v + disc - 0.5f)));
    if (i1 < i0 || j1 < j0 || i1 - i0 > 16 || j1 - j0 > 16) continue;
    ++cases;
    full_width += i1 - i0 == 16;
    // What the test must see, pixel by pixel.
    std::vector<std::int32_t> want;
    int want_count = 0;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double du = i + 0.5 - u, dv = j + 0.5 - v;
        const float fdu = static_cast<float>(i) + 0.5f - u, fdv = static_cast<float>(j) + 0.5f - v;
        if (!(fdu * fdu <= disc * disc - fdv * fdv)) continue;
        ASSERT_LE(du * du + dv * dv, disc * disc * 1.0001 + 1e-4);
        ++want_count;
        const float d = map[j * n + i];
        if (std::isnan(d) || d < limit) want.push_back(j * n + i);
      }
    listed_any += !want.empty();
    for (Isa isa : SupportedIsas()) {
      std::int32_t out[17 * 17];
      int listed = -1;
      const int count =
          DiscPixels(map.data(), n, i0, i1, j0, j1, u, v, disc * disc, limit, out, &listed, isa);
      ASSERT_EQ(count, want_count) << ToString(isa) << " trial " << trial;
      ASSERT_EQ(std::vector<std::int32_t>(out, out + listed), want) << ToString(isa) << " trial " << trial;
    }
  }
  EXPECT_GT(cases, 2000);
  EXPECT_GT(listed_any, 1000);
  EXPECT_GT(full_width, 10);
}

TEST(AttentionTexture, EachBlockHoldsItsTexelsRowMajor) {
  constexpr int kB = TextureBlocks::kBlock;
  std::set<std::size_t> places;
  for (std::uint32_t y = 0; y < kB; ++y)
    for (std::uint32_t x = 0; x < kB; ++x) {
      const std::size_t p = TextureBlocks::PlaceInBlock(x + 3 * kB, y + 5 * kB);  // any block
      places.insert(p);
      EXPECT_EQ(p, y * kB + x);
    }
  EXPECT_EQ(places.size(), static_cast<std::size_t>(kB * kB));
  AttentionTexture t(100);  // 4 tiles of 4 × 4 blocks a side, the last ones partly outside
  EXPECT_EQ(TextureBlocks::TilesPerSide(t), 4);
  EXPECT_EQ(TextureBlocks::Of(t, 37, 70), (2u * 4u + 1u) * 16u + 0u);  // tile (1, 2), its first block
  EXPECT_EQ(TextureBlocks::Of(t, 99, 99), (3u * 4u + 3u) * 16u + 0u);  // tile (3, 3): texels 96–99
  EXPECT_EQ(TextureBlocks::Of(t, 63, 40), (1u * 4u + 1u) * 16u + 7u);  // tile (1, 1), block (3, 1)
  // Values written through Add come back through At, BlockIfAny and ToFloat.
  t.Add(37, 70, 2.5);
  t.Add(99, 99, 1.0);
  EXPECT_EQ(t.At(37, 70), 2.5);
  EXPECT_EQ(t.At(99, 99), 1.0);
  EXPECT_EQ(t.At(38, 70), 0.0);
  EXPECT_EQ(TextureBlocks::IfAny(t, TextureBlocks::Of(t, 37, 70))[6 * 8 + 5], 2.5);
  EXPECT_EQ(TextureBlocks::IfAny(t, TextureBlocks::Of(t, 0, 0)), nullptr);
  EXPECT_EQ(t.blocks_allocated(), 2u);
  const std::vector<float> f = t.ToFloat();
  EXPECT_EQ(f[70 * 100 + 37], 2.5f);
  EXPECT_EQ(f[99 * 100 + 99], 1.0f);
  EXPECT_EQ(std::count(f.begin(), f.end(), 0.0f), 100 * 100 - 2);
}

}  // namespace
}  // namespace regard::heatmap::internal
