#include "regard/heatmap/export.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "regard/core/files.h"
#include "regard/testing/support.h"

namespace regard::heatmap {
namespace {

AttentionTexture Blob() {
  AttentionTexture t(64);
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i) {
      const double r2 = (i - 20.0) * (i - 20.0) + (j - 40.0) * (j - 40.0);
      if (r2 < 100) t.Add(i, j, 0.3 * std::exp(-r2 / 20) + 1e-7 * i);
    }
  return t;
}

TEST(AttentionExr, RoundTripIsExactWithMetadata) {
  const AttentionTexture t = Blob();
  const auto path = (testing::TempDir() / "shelf.exr").string();
  ASSERT_TRUE(WriteAttentionExr(t, path, {{"units", "seconds"}, {"theta_deg", "1"}, {"viewer", "P07"}}).ok());
  auto back = ReadAttentionExr(path);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->resolution, 64);
  EXPECT_EQ(back->values, t.ToFloat());
  EXPECT_EQ(back->metadata.at("units"), "seconds");
  EXPECT_EQ(back->metadata.at("viewer"), "P07");
  EXPECT_FALSE(ReadAttentionExr("/nonexistent.exr").ok());
  EXPECT_FALSE(WriteAttentionExr(t, "/nonexistent/dir/x.exr", {}).ok());
}

// Target names come from a stranger's scene: a 308-character node name, and two names that differ
// only where file names cannot ("a/b" and "a_b"), each get a file of their own, named in full in
// its metadata.
TEST(AttentionSetFiles, LongAndCollidingNamesEachGetTheirOwnFile) {
  AttentionSet set;
  const std::string long_name = "product_" + std::string(300, 'x');
  set.names = {long_name, "a/b", "a_b"};
  for (int k = 0; k < 3; ++k) set.textures.push_back(Blob());
  set.textures[1].Add(0, 0, 1.0);  // three different textures
  set.textures[2].Add(0, 0, 2.0);
  const auto dir = testing::TempDir() / "names";
  SetWriteOptions o;
  o.jobs = 1;
  ASSERT_TRUE(WriteAttentionSet(set, {}, dir, o).ok());
  std::size_t exr = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir)) {
    EXPECT_LE(f.path().filename().string().size(), 255u);
    if (f.path().extension() != ".exr") continue;
    ++exr;
    auto back = ReadAttentionExr(f.path().string());
    ASSERT_TRUE(back.ok()) << back.status().message();
    const std::string name = back->metadata.at("target");
    const auto k =
        static_cast<std::size_t>(std::find(set.names.begin(), set.names.end(), name) - set.names.begin());
    ASSERT_LT(k, 3u) << name;
    EXPECT_EQ(back->values, set.textures[k].ToFloat()) << name;
  }
  EXPECT_EQ(exr, 3u);
}

TEST(DifferencePng, RedWhereAHoldsMoreBlueWhereBDoesClearWhereEqual) {
  AttentionTexture d(32);
  d.Add(4, 4, 0.2);     // a − b > 0, at full colour
  d.Add(20, 20, -0.2);  // b more
  d.Add(10, 10, 0.02);  // a tenth of the top: the red end, 10 % opaque
  const auto path = (testing::TempDir() / "diff.png").string();
  ASSERT_TRUE(WriteDifferencePng(d, 0.2, path).ok());
  OIIO_NAMESPACE::ImageSpec raw;  // the file's colours as written, not multiplied by alpha on reading
  raw.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO_NAMESPACE::ImageInput::open(path, &raw);
  ASSERT_TRUE(in);
  ASSERT_EQ(in->spec().nchannels, 4);
  std::vector<unsigned char> px(32 * 32 * 4);
  ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO_NAMESPACE::TypeDesc::UINT8, px.data()));
  auto at = [&](int x, int y) { return &px[(static_cast<std::size_t>(y) * 32 + x) * 4]; };
  // The ends of the cool-warm map: (0.706, 0.016, 0.150) and (0.230, 0.299, 0.754).
  EXPECT_NEAR(at(4, 4)[0], 180, 2);
  EXPECT_NEAR(at(4, 4)[2], 38, 2);
  EXPECT_EQ(at(4, 4)[3], 255);
  EXPECT_NEAR(at(20, 20)[0], 59, 2);
  EXPECT_NEAR(at(20, 20)[2], 192, 2);
  EXPECT_EQ(at(20, 20)[3], 255);
  // A tenth of the top: the same red end, as written (not divided by alpha), at alpha 0.1 — a faint
  // tint over the surface, not the map's light middle (0.55 along it, nearly white) at 40 %.
  EXPECT_NEAR(at(10, 10)[3], 26, 1);
  EXPECT_NEAR(at(10, 10)[0], 180, 2);
  EXPECT_NEAR(at(10, 10)[2], 38, 2);
  EXPECT_EQ(at(0, 31)[3], 0);  // no difference: clear
  EXPECT_EQ(in->spec().get_string_attribute("regard:top"), "0.20000000000000001");
}

TEST(DifferenceColours, TheCoolWarmEndsOverTheGreySurfaceWithZeroAsTheSurface) {
  auto c = DifferenceColours(5);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  ASSERT_EQ(c->size(), 5u);
  // −top and +top: the cool-warm map's ends (sRGB knots (0.230, 0.299, 0.754), (0.706, 0.016, 0.150));
  // 0: the grey, 0.45 in linear light (sRGB 179); half way: in between, in linear light.
  EXPECT_NEAR((*c)[0][2], 192, 1);
  EXPECT_NEAR((*c)[4][0], 180, 1);
  EXPECT_NEAR((*c)[4][1], 4, 1);
  for (int k = 0; k < 3; ++k) EXPECT_EQ((*c)[2][static_cast<std::size_t>(k)], 179) << k;
  auto linear = [](int v) { return std::pow((v / 255.0 + 0.055) / 1.055, 2.4); };
  EXPECT_NEAR(linear((*c)[3][1]), 0.5 * 0.45 + 0.5 * linear(4), 0.01);
  EXPECT_FALSE(DifferenceColours(1).ok());
}

TEST(HeatmapPng, ColourMapAndAlphaFollowTheScale) {
  const AttentionTexture t = Blob();
  ColorOptions o;
  ASSERT_EQ(o.Check(), "");
  const double top = TopValue({&t}, o);
  EXPECT_DOUBLE_EQ(top, t.Max());
  const auto path = (testing::TempDir() / "shelf.png").string();
  ASSERT_TRUE(WriteHeatmapPng(t, top, o, path).ok());
  OIIO_NAMESPACE::ImageSpec raw;  // the colours as written, not multiplied by alpha on reading
  raw.attribute("oiio:UnassociatedAlpha", 1);
  auto in = OIIO_NAMESPACE::ImageInput::open(path, &raw);
  ASSERT_TRUE(in);
  ASSERT_EQ(in->spec().nchannels, 4);
  std::vector<unsigned char> px(64 * 64 * 4);
  ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO_NAMESPACE::TypeDesc::UINT8, px.data()));
  auto at = [&](int x, int y) { return &px[(static_cast<std::size_t>(y) * 64 + x) * 4]; };
  // The peak (20, 40) is the top of viridis (yellow: R, G high, B low) and opaque; nothing at (60, 5).
  EXPECT_GT(at(20, 40)[0], 200);
  EXPECT_GT(at(20, 40)[1], 200);
  EXPECT_LT(at(20, 40)[2], 80);
  EXPECT_EQ(at(20, 40)[3], 255);
  EXPECT_EQ(at(60, 5)[3], 0);
  // The value at full colour and what the colours mean travel in the file's text.
  EXPECT_EQ(in->spec().get_string_attribute("regard:top"), ExactText(top));
  EXPECT_EQ(in->spec().get_string_attribute("regard:colormap"), "viridis");
  EXPECT_EQ(in->spec().get_string_attribute("regard:units"), "seconds of attention per texel");
  // A faint texel shows viridis' sRGB blue-violet (0.135 of the top: about (71, 38, 118)) under its
  // partial alpha, not a colour divided by that alpha and washed out toward white.
  const double s = t.At(26, 42) / top;
  ASSERT_NEAR(s, 0.135, 0.005);
  EXPECT_NEAR(at(26, 42)[3], 4 * s * 255, 1.5);
  EXPECT_LT(at(26, 42)[0], 90);
  EXPECT_LT(at(26, 42)[1], 60);
  EXPECT_GT(at(26, 42)[2], 100);  // (as linear values, unencoded, it was (16, 8, 52))
  EXPECT_LT(at(26, 42)[2], 135);
  // The emissive variant: RGB premultiplied by that alpha, black where no one looked.
  const auto glow = (testing::TempDir() / "shelf.emissive.png").string();
  ASSERT_TRUE(WriteEmissivePng(t, top, o, glow).ok());
  auto g = OIIO_NAMESPACE::ImageInput::open(glow);
  ASSERT_TRUE(g);
  ASSERT_EQ(g->spec().nchannels, 3);
  std::vector<unsigned char> rgb(64 * 64 * 3);
  ASSERT_TRUE(g->read_image(0, 0, 0, 3, OIIO_NAMESPACE::TypeDesc::UINT8, rgb.data()));
  EXPECT_EQ(rgb[(5 * 64 + 60) * 3 + 0] + rgb[(5 * 64 + 60) * 3 + 1] + rgb[(5 * 64 + 60) * 3 + 2], 0);
  EXPECT_EQ(rgb[(40 * 64 + 20) * 3 + 0], at(20, 40)[0]);  // opaque at the peak: the same colour
  // Percentile and absolute scales; a colour map name with a typo is refused.
  ColorOptions p;
  p.scale = Scale::kPercentile;
  p.percentile = 50;
  EXPECT_LT(TopValue({&t}, p), top);
  ColorOptions a;
  a.scale = Scale::kAbsolute;
  EXPECT_NE(a.Check().find("absolute_s"), std::string::npos);
  a.absolute_s = 2.0;
  EXPECT_DOUBLE_EQ(TopValue({&t}, a), 2.0);
  ColorOptions bad;
  bad.colormap = "virdis";
  EXPECT_NE(bad.Check().find("expected viridis"), std::string::npos);
}

TEST(Names, ScalesAndKernelsAreParsedByTheNamesTheStudyFileAndCommandsTake) {
  Scale scale = Scale::kMax;
  EXPECT_TRUE(ParseScale("percentile", &scale));
  EXPECT_EQ(scale, Scale::kPercentile);
  EXPECT_TRUE(ParseScale("absolute", &scale));
  EXPECT_EQ(scale, Scale::kAbsolute);
  EXPECT_TRUE(ParseScale("max", &scale));
  EXPECT_EQ(scale, Scale::kMax);
  EXPECT_FALSE(ParseScale("maximum", &scale));
  EXPECT_EQ(scale, Scale::kMax);  // untouched
  Kernel kernel = Kernel::kGaussian3d;
  EXPECT_TRUE(ParseKernel("cone", &kernel));
  EXPECT_EQ(kernel, Kernel::kCone);
  EXPECT_TRUE(ParseKernel("gaussian", &kernel));
  EXPECT_EQ(kernel, Kernel::kGaussian3d);
  EXPECT_FALSE(ParseKernel("Gaussian", &kernel));
}

}  // namespace
}  // namespace regard::heatmap
