#include "regard/heatmap/seams.h"

#include <gtest/gtest.h>

namespace regard::heatmap {
namespace {

TEST(DilateIntoGutters, EachGutterTexelTakesItsNearestChartAndChartsStayAsTheyWere) {
  // 32 × 32: chart A is columns 0–9 (value 1 + row/100), chart B columns 16–31 (value 5); the gutter
  // 10–15 is six texels wide. Margin 2: columns 10–11 take A's edge, 14–15 B's, 12–13 stay empty.
  const int res = 32;
  std::vector<float> v(res * res, 0.0f);
  std::vector<std::uint8_t> covered(res * res, 0);
  for (int y = 0; y < res; ++y)
    for (int x = 0; x < res; ++x) {
      const int i = y * res + x;
      if (x < 10) covered[i] = 1, v[i] = 1.0f + static_cast<float>(y) / 100.0f;
      if (x >= 16) covered[i] = 1, v[i] = 5.0f;
    }
  const std::vector<float> before = v;
  DilateIntoGutters(&v, res, covered, 2);
  for (int y = 0; y < res; ++y)
    for (int x = 0; x < res; ++x) {
      const int i = y * res + x;
      if (covered[i]) {
        EXPECT_EQ(v[i], before[i]);
      } else if (x <= 11) {
        EXPECT_FLOAT_EQ(v[i], 1.0f + static_cast<float>(y) / 100.0f)
            << x << "," << y;  // the edge texel of its own row
      } else if (x >= 14) {
        EXPECT_EQ(v[i], 5.0f) << x << "," << y;
      } else {
        EXPECT_EQ(v[i], 0.0f) << x << "," << y;
      }
    }
  // A wide margin fills the whole gutter, split half way.
  v = before;
  DilateIntoGutters(&v, res, covered, 8);
  for (int y = 0; y < res; ++y) {
    EXPECT_FLOAT_EQ(v[y * res + 12], 1.0f + static_cast<float>(y) / 100.0f);
    EXPECT_EQ(v[y * res + 13], 5.0f);
  }
  // A bilinear sample on chart A's border (between columns 9 and 10) now reads A's value, not half.
  EXPECT_FLOAT_EQ(0.5f * (v[9] + v[10]), v[9]);
  EXPECT_FLOAT_EQ(0.5f * (before[9] + before[10]), 0.5f * before[9]);
}

TEST(DilateIntoGutters, NothingCoveredOrNoMarginChangesNothing) {
  std::vector<float> v(16, 0.0f);
  v[3] = 2;
  const std::vector<float> before = v;
  DilateIntoGutters(&v, 4, std::vector<std::uint8_t>(16, 0), 3);
  EXPECT_EQ(v, before);
  std::vector<std::uint8_t> one(16, 0);
  one[3] = 1;
  DilateIntoGutters(&v, 4, one, 0);
  EXPECT_EQ(v, before);
  DilateIntoGutters(&v, 4, one, 1);
  EXPECT_EQ(v[2], 2.0f);  // the left neighbour
  EXPECT_EQ(v[7], 2.0f);  // the one below
  EXPECT_EQ(v[0], 0.0f);  // three texels away
}

}  // namespace
}  // namespace regard::heatmap
