#include "block_kernel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "regard/heatmap/texture.h"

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
// a depth uncertainty along a slanted line of sight).
struct Block {
  std::vector<float> x, y, z;
  Gaussian g{};
};

Block MakeBlock(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.03f, 0.03f);
  Block b;
  for (int i = 0; i < kBlockTexels; ++i) {
    b.x.push_back(0.2f + u(rng)), b.y.push_back(-0.1f + u(rng)), b.z.push_back(1.0f + u(rng));
  }
  b.g.px = 0.2f, b.g.py = -0.1f, b.g.pz = 1.0f;
  b.g.gxx = 1.2f, b.g.gyy = 0.9f, b.g.gzz = 1.0f, b.g.gxy = 0.2f, b.g.gxz = -0.1f, b.g.gyz = 0.05f;
  b.g.hx = 0.6f, b.g.hy = 0.0f, b.g.hz = 0.8f, b.g.coef = 0.3f;
  const double sigma = 0.012;
  b.g.cut2 = static_cast<float>(9 * sigma * sigma);
  b.g.inv2s2 = static_cast<float>(1 / (2 * sigma * sigma));
  return b;
}

TEST(GaussianWeights, EveryBuildMatchesTheClosedFormInDouble) {
  std::vector<Isa> builds = {Isa::kPortable};
  if (BestIsa() != Isa::kPortable) builds.push_back(BestIsa());
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const Block b = MakeBlock(seed);
    const Gaussian& g = b.g;
    int want_in = 0;
    std::vector<double> want(kBlockTexels, 0.0);
    for (int i = 0; i < kBlockTexels; ++i) {
      const double dx = b.x[i] - g.px, dy = b.y[i] - g.py, dz = b.z[i] - g.pz;
      const double along = g.hx * dx + g.hy * dy + g.hz * dz;
      const double r2 = g.gxx * dx * dx + g.gyy * dy * dy + g.gzz * dz * dz + g.gxy * dx * dy +
                        g.gxz * dx * dz + g.gyz * dy * dz - g.coef * along * along;
      // Points within round-off of the cut may fall either side of it: keep them out of the test.
      if (std::abs(r2 - g.cut2) < 1e-5 * g.cut2) continue;
      if (r2 <= g.cut2) ++want_in, want[i] = std::exp(-r2 * g.inv2s2);
    }
    ASSERT_GT(want_in, 0);
    ASSERT_LT(want_in, kBlockTexels);
    for (Isa isa : builds) {
      SCOPED_TRACE(ToString(isa));
      std::vector<float> w(kBlockTexels, -1.0f);
      const int in = GaussianWeights(b.x.data(), b.y.data(), b.z.data(), g, w.data(), isa);
      EXPECT_EQ(in, want_in);
      for (int i = 0; i < kBlockTexels; ++i) {
        if (want[i] == 0) {
          EXPECT_EQ(w[i], 0.0f) << i;
        } else {
          EXPECT_NEAR(w[i] / want[i], 1.0, 1e-5) << i;
        }
      }
      std::vector<double> out(kBlockTexels, 1.0);
      AddScaled(w.data(), 0.25, out.data(), isa);
      for (int i = 0; i < kBlockTexels; ++i) EXPECT_DOUBLE_EQ(out[i], 1.0 + 0.25 * static_cast<double>(w[i]));
    }
  }
}

TEST(AttentionTexture, EachBlockIsOneRunOfItsTile) {
  constexpr int kTile = AttentionTexture::kTile, kB = AttentionTexture::kBlock;
  std::set<std::size_t> places;
  for (std::uint32_t y = 0; y < kTile; ++y)
    for (std::uint32_t x = 0; x < kTile; ++x) {
      const std::size_t p = AttentionTexture::PlaceInTile(x + 3 * kTile, y + 5 * kTile);  // any tile
      places.insert(p);
      // The block's first texel (its top-left), then row-major within the block.
      const std::size_t first = AttentionTexture::PlaceInTile(x / kB * kB, y / kB * kB);
      EXPECT_EQ(first % (kB * kB), 0u);
      EXPECT_EQ(p, first + (y % kB) * kB + x % kB);
    }
  EXPECT_EQ(places.size(), static_cast<std::size_t>(kTile * kTile));
  EXPECT_EQ(*places.rbegin(), static_cast<std::size_t>(kTile * kTile - 1));
  // Values written through Add come back through At.
  AttentionTexture t(100);
  t.Add(37, 70, 2.5);
  t.Add(99, 99, 1.0);
  EXPECT_EQ(t.At(37, 70), 2.5);
  EXPECT_EQ(t.At(99, 99), 1.0);
  EXPECT_EQ(t.At(38, 70), 0.0);
  EXPECT_EQ(t.ToFloat()[70 * 100 + 37], 2.5f);
}

}  // namespace
}  // namespace regard::heatmap::internal
