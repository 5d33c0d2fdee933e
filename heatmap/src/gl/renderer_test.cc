// Reviewer renders on the headless context: colours from the shading's closed form, the heat map
// on and off, attention that moves with its object, and a picture of the supermarket against a
// reference checked in as a PNG (llvmpipe here; a GPU draws within the tolerance).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "../image_io_module.h"
#include "regard/heatmap/render.h"
#include "regard/scene/shapes.h"
#include "regard/scene/synth.h"
#include "regard/testing/support.h"
#include "test_scenes.h"

namespace regard::heatmap {
namespace {

using test_scenes::Look;
using Scene = test_scenes::Bench;

// sRGB encoding of a linear value, as 8 bits.
int Srgb8(double linear) {
  const double v = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
  return static_cast<int>(std::lround(255 * std::clamp(v, 0.0, 1.0)));
}
double Linear(int srgb8) {
  const double v = srgb8 / 255.0;
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

int Px(const RenderImage& im, int x, int y, int c) {
  return im.rgba.at(4 * (static_cast<std::size_t>(y) * im.width + x) +
                    static_cast<std::size_t>(c));  // checked
}

// The centroid (x, y) of the pixels where two pictures differ by more than 24 in a channel.
Vec2d ChangedCentroid(const RenderImage& a, const RenderImage& b, int* count) {
  Vec2d sum(0.0);
  *count = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x)
      for (int c = 0; c < 3; ++c)
        if (std::abs(Px(a, x, y, c) - Px(b, x, y, c)) > 24) {
          sum += Vec2d(x + 0.5, y + 0.5), ++*count;
          break;
        }
  return *count ? sum / static_cast<double>(*count) : sum;
}

struct Plane {
  Scene s;
  AttentionSet set;
  Plane() {
    scene::AddNode(&s.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
    s.Finish({"plane"});
    BakeOptions o;
    o.resolution = 256;
    auto baker = CpuBaker::Create(s.scene, s.targets, &*s.caster, nullptr, o);
    EXPECT_TRUE(baker.ok());
    baker->Bake({Look(Vec3d(0, 0, -1), 0.5)}, &set);
  }
};

TEST(Renderer, ShadesThePlaneAndPaintsTheSpotInTheColourMapsTopColour) {
  Plane p;
  RenderOptions o;
  o.width = 160, o.height = 120;
  o.opacity = 1;
  auto r = Renderer::Create(p.s.scene, p.s.targets, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  // 1.5 m in front: the plane spans ±18.4°, the picture ±20° high and ±25.9° wide.
  Camera wide;
  wide.eye = Vec3d(0, 0, 0.5), wide.look_at = Vec3d(0, 0, -1);
  Camera narrow = wide;  // 10°: σ = tan 1° m at 1.5 m is 8 pixels
  narrow.fov_y_deg = 10;
  const scene::SceneState rest = scene::RestState(p.s.scene);
  std::vector<RenderImage> heat, plain;
  for (bool with : {true, false}) {
    ASSERT_TRUE((*r)->SetAttention(with ? &p.set : nullptr, 0).ok());
    for (const Camera& c : {wide, narrow}) {
      auto im = (*r)->Render(c, rest);
      ASSERT_TRUE(im.ok()) << im.status().ToString();
      ASSERT_EQ(im->width, 160);
      ASSERT_EQ(im->height, 120);
      (with ? heat : plain).push_back(std::move(*im));
    }
  }
  // Straight on at the centre: the default material's 0.8 grey · (0.25 + 0.55 head light) plus the
  // specular 0.08; under the spot's top, the colour map's last entry (head light 1: unshaded).
  const int grey = Srgb8(0.8 * 0.8 + 0.08);
  auto io = detail::ImageIoModule();
  ASSERT_TRUE(io.ok()) << io.status().ToString();
  std::vector<float> lut;
  ASSERT_EQ((*io)->ColormapTable("viridis", 256, &lut), "");
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(Px(plain[1], 80, 60, c), grey, 1) << c;
    EXPECT_NEAR(Px(heat[1], 80, 60, c), Srgb8(lut[3 * 255 + static_cast<std::size_t>(c)]), 2) << c;
    // Beside the plane: the background; on it away from the spot, the surface as it was.
    EXPECT_EQ(Px(heat[0], 2, 60, c), 255);
    EXPECT_EQ(Px(heat[0], 80, 2, c), 255);
    EXPECT_EQ(Px(heat[0], 110, 90, c), Px(plain[0], 110, 90, c));
  }
  // The spot where the look went, its colour reaching out to where alpha (4 v / top) passes 1/8:
  // r = σ √(2 ln 32) = 2.6σ.
  int changed = 0;
  const Vec2d at = ChangedCentroid(heat[1], plain[1], &changed);
  EXPECT_NEAR(at.x, 80, 0.5);
  EXPECT_NEAR(at.y, 60, 0.5);
  const double sigma_px = 60 / std::tan(glm::radians(5.0)) * std::tan(glm::radians(1.0)) / 1.5;
  const double reach = 2.6 * sigma_px;
  EXPECT_GT(changed, 0.6 * kPi * reach * reach);
  EXPECT_LT(changed, 1.4 * kPi * reach * reach);
}

TEST(Renderer, TheSpotMovesWithItsObject) {
  Plane p;
  RenderOptions o;
  o.width = 160, o.height = 120;
  auto r = Renderer::Create(p.s.scene, p.s.targets, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  Camera cam;
  cam.eye = Vec3d(0, 0, 0), cam.look_at = Vec3d(0, 0, -1);
  scene::SceneState moved = scene::RestState(p.s.scene);
  moved.world_from_node[0] = glm::translate(glm::dmat4(1.0), Vec3d(0.15, 0.1, -1.0));
  ASSERT_TRUE((*r)->SetAttention(nullptr, 0).ok());
  auto plain = (*r)->Render(cam, moved);
  ASSERT_TRUE((*r)->SetAttention(&p.set, 0).ok());
  auto heat = (*r)->Render(cam, moved);
  ASSERT_TRUE(plain.ok() && heat.ok());
  int changed = 0;
  const Vec2d at = ChangedCentroid(*heat, *plain, &changed);
  // 0.15 m right and 0.1 m up at 1 m: 60 / tan 20° pixels per metre; rows grow downwards.
  const double per_m = 60 / std::tan(glm::radians(20.0));
  EXPECT_GT(changed, 50);
  EXPECT_NEAR(at.x, 80 + 0.15 * per_m, 1.0);
  EXPECT_NEAR(at.y, 60 - 0.1 * per_m, 1.0);
}

TEST(Renderer, ADifferenceIsRedWhereTheFirstLookedMoreAndBlueWhereTheSecondDidAndFadesToTheSurface) {
  Plane p;
  BakeOptions bo;
  bo.resolution = 256;
  auto baker = CpuBaker::Create(p.s.scene, p.s.targets, &*p.s.caster, nullptr, bo);
  ASSERT_TRUE(baker.ok());
  AttentionSet a, b;
  baker->Bake({Look(Vec3d(-0.15, 0, -1), 0.5)}, &a);
  baker->Bake({Look(Vec3d(0.15, 0, -1), 0.5)}, &b);
  AttentionSet diff = a;
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 256; ++x)
      if (const double v = b.textures[0].At(x, y); v != 0) diff.textures[0].Add(x, y, -v);
  RenderOptions o;
  o.width = 160, o.height = 120;
  o.opacity = 1;
  auto r = Renderer::Create(p.s.scene, p.s.targets, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  Camera cam;  // 1 m away, 20°: 340 pixels per metre, σ 6 pixels
  cam.eye = Vec3d(0.0), cam.look_at = Vec3d(0, 0, -1), cam.fov_y_deg = 20;
  const scene::SceneState rest = scene::RestState(p.s.scene);
  EXPECT_FALSE((*r)->SetDifference(diff, 0).ok());
  ASSERT_TRUE((*r)->SetDifference(diff, a.textures[0].Max()).ok());
  auto im = (*r)->Render(cam, rest);
  ASSERT_TRUE((*r)->SetAttention(nullptr, 0).ok());
  auto plain = (*r)->Render(cam, rest);
  ASSERT_TRUE(im.ok() && plain.ok());
  auto io = detail::ImageIoModule();
  ASSERT_TRUE(io.ok());
  std::vector<float> cw;
  ASSERT_EQ((*io)->ColormapTable("coolwarm", 256, &cw), "");
  const int dx = static_cast<int>(std::lround(0.15 * 60 / std::tan(glm::radians(10.0))));
  for (int c = 0; c < 3; ++c) EXPECT_EQ(Px(*im, 80, 60, c), Px(*plain, 80, 60, c)) << c;  // 8.6σ from both
  EXPECT_GT(Px(*im, 80 - dx, 60, 0), Px(*im, 80 - dx, 60, 2) + 100);                      // red
  EXPECT_GT(Px(*im, 80 + dx, 60, 2), Px(*im, 80 + dx, 60, 0) + 100);                      // blue
  // Along the row through each spot the picture is the surface blended toward the cool-warm map's
  // end colour by |v| / top — the Gaussian exp(−d²/2σ²), σ = tan 1° · 1.011 m · 340 px/m = 6.0 px —
  // so a small difference is a faint tint of its side's colour, never a light blob (the map's own
  // middle). The blend read back from the green channel (where surface and end differ most).
  const double sigma_px =
      std::tan(glm::radians(1.0)) * std::hypot(1.0, 0.15) * 60 / std::tan(glm::radians(10.0));
  for (int side : {-1, 1}) {
    const std::size_t end = side < 0 ? 3 * 255 : 0;  // a's spot (left): red; b's (right): blue
    for (int d = 0; d <= 12; ++d) {
      const int x = 80 + side * dx + d;
      const double surface = Linear(Px(*plain, x, 60, 1)), got = Linear(Px(*im, x, 60, 1));
      const double blend = (got - surface) / (cw[end + 1] - surface);
      EXPECT_NEAR(blend, std::exp(-d * d / (2 * sigma_px * sigma_px)), 0.06) << side << " " << d;
      for (int c = 0; c < 3; ++c)  // every channel on the same line from the surface to the end colour
        EXPECT_NEAR(Px(*im, x, 60, c),
                    Srgb8((1 - blend) * Linear(Px(*plain, x, 60, c)) + blend * cw[end + c]), 3)
            << side << " " << d << " " << c;
    }
  }
}

TEST(Renderer, UnderAHeatMapTheSceneIsGreyUnlessItsOwnColoursAreAskedFor) {
  Plane p;
  scene::Material red;
  red.base_color = scene::Vec4f(0.8f, 0.1f, 0.05f, 1.0f);
  p.s.scene.materials.push_back(red);
  p.s.scene.meshes[0].primitives[0].material = 0;
  Camera cam;
  cam.eye = Vec3d(0, 0, 0.5), cam.look_at = Vec3d(0, 0, -1);
  const scene::SceneState rest = scene::RestState(p.s.scene);
  auto at = [&](SceneColors colours, bool heat) {
    RenderOptions o;
    o.width = 160, o.height = 120;
    o.scene_colors = colours;
    auto r = Renderer::Create(p.s.scene, p.s.targets, o);
    EXPECT_TRUE(r.ok()) << r.status().ToString();
    EXPECT_TRUE((*r)->SetAttention(heat ? &p.set : nullptr, 0).ok());
    auto im = (*r)->Render(cam, rest);
    EXPECT_TRUE(im.ok());
    return std::array<int, 3>{Px(*im, 110, 90, 0), Px(*im, 110, 90, 1), Px(*im, 110, 90, 2)};  // off the spot
  };
  const auto grey = at(SceneColors::kGrey, true), own = at(SceneColors::kOriginal, true),
             plain = at(SceneColors::kGrey, false);
  // Grey: the material's luminance (Rec. 709 weights, linear light) under the same light.
  const double luminance = 0.2126 * 0.8 + 0.7152 * 0.1 + 0.0722 * 0.05;
  const double light = (Linear(own[0]) - Linear(own[2])) / (0.8 - 0.05);  // diffuse term, from two channels
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(grey[c], grey[0], 1) << c;
  EXPECT_NEAR(Linear(grey[0]) - Linear(own[2]), (luminance - 0.05) * light, 0.01);
  EXPECT_GT(own[0], own[1] + 100);  // red as it is
  EXPECT_EQ(plain, own);            // without a heat map, the scene's own colours either way
}

TEST(Renderer, TheColourBarShowsTheMapTheScaleAndTheCaption) {
  RenderImage im;
  im.width = 480, im.height = 300;  // text 10 px, bar 120 px
  im.rgba.assign(static_cast<std::size_t>(im.width) * im.height * 4, 0);
  for (std::size_t i = 3; i < im.rgba.size(); i += 4) im.rgba[i] = 255;
  ColorBar bar;
  bar.top = 0.25, bar.opacity = 1, bar.caption = "attention, s per texel";
  ASSERT_TRUE(DrawColorBar(bar, &im).ok());
  // A white box in the lower right corner; the rest of the picture untouched.
  EXPECT_EQ(Px(im, 10, 10, 0), 0);
  EXPECT_EQ(Px(im, im.width - 1, im.height - 1, 0), 0);  // the margin
  int box_left = im.width, box_top = im.height;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (Px(im, x, y, 0) > 0) box_left = std::min(box_left, x), box_top = std::min(box_top, y);
  EXPECT_GT(box_left, im.width / 2);
  EXPECT_GT(box_top, im.height * 3 / 4);
  // Along the bar's top row, the viridis blend over the grey: find the bar as the row of the box
  // with the most distinct colours, then check its right end is the map's top entry.
  auto io = detail::ImageIoModule();
  ASSERT_TRUE(io.ok());
  std::vector<float> lut;
  ASSERT_EQ((*io)->ColormapTable("viridis", 256, &lut), "");
  int bar_row = -1, best = 0;
  for (int y = box_top; y < im.height; ++y) {
    int greenish = 0;
    for (int x = box_left; x < im.width; ++x) greenish += Px(im, x, y, 1) > Px(im, x, y, 0) + 40;
    if (greenish > best) best = greenish, bar_row = y;
  }
  ASSERT_GE(bar_row, 0);
  EXPECT_GT(best, 60);       // most of the 120 px bar is viridis' greens and teals
  int right = im.width - 1;  // the last greenish pixel, then on to the bar's dark outline
  while (right > box_left && !(Px(im, right, bar_row, 1) > Px(im, right, bar_row, 0) + 40)) --right;
  while (right + 1 < im.width && Px(im, right + 1, bar_row, 0) > 60) ++right;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(Px(im, right, bar_row, c), Srgb8(lut[3 * 255 + c]), 6) << c;
  // Text: dark pixels above and below the bar (the caption, the ticks' labels).
  int dark_above = 0, dark_below = 0;
  for (int y = box_top; y < im.height; ++y)
    for (int x = box_left; x < im.width; ++x) {
      if (Px(im, x, y, 0) >= 90 || Px(im, x, y, 1) >= 90 || Px(im, x, y, 2) >= 90) continue;
      if (y < bar_row - 2) ++dark_above;
      if (y > bar_row + 12) ++dark_below;
    }
  EXPECT_GT(dark_above, 40);
  EXPECT_GT(dark_below, 20);
  // A difference's bar, on the same row: the cool-warm map's blue end at its left, its red end at
  // its right, the grey surface (0.45, linear) in the middle.
  RenderImage d = im;
  std::fill(d.rgba.begin(), d.rgba.end(), 255);
  bar.difference = true;
  ASSERT_TRUE(DrawColorBar(bar, &d).ok());
  std::vector<float> cw;
  ASSERT_EQ((*io)->ColormapTable("coolwarm", 256, &cw), "");
  int left = box_left, end = im.width - 1;
  while (left < end && Px(d, left, bar_row, 2) < Px(d, left, bar_row, 0) + 60) ++left;
  while (end > left && Px(d, end, bar_row, 0) < Px(d, end, bar_row, 2) + 60) --end;
  ASSERT_GT(end - left, 100);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(Px(d, left, bar_row, c), Srgb8(cw[c]), 6) << c;
    EXPECT_NEAR(Px(d, end, bar_row, c), Srgb8(cw[3 * 255 + c]), 6) << c;
    EXPECT_NEAR(Px(d, (left + end) / 2, bar_row, c), Srgb8(0.45), 6) << c;
  }
  bar.top = 0;
  EXPECT_FALSE(DrawColorBar(bar, &d).ok());
  RenderImage tiny;
  tiny.width = tiny.height = 20;
  tiny.rgba.assign(20 * 20 * 4, 7);
  bar.top = 1;
  ASSERT_TRUE(DrawColorBar(bar, &tiny).ok());
  EXPECT_EQ(tiny.rgba, std::vector<std::uint8_t>(20 * 20 * 4, 7));  // too small for a bar: left alone
}

TEST(Renderer, BadCamerasAndColourMapsAreNamed) {
  Plane p;
  RenderOptions o;
  o.width = 64, o.height = 64;
  o.color.colormap = "no-such-map";
  auto bad = Renderer::Create(p.s.scene, p.s.targets, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("no-such-map"), std::string::npos) << bad.status().ToString();
  o.color.colormap = "inferno";
  o.width = 4;
  EXPECT_NE(Renderer::Create(p.s.scene, p.s.targets, o).status().message().find("16 to 8192 pixels"),
            std::string::npos);
  o.width = 64;
  auto r = Renderer::Create(p.s.scene, p.s.targets, o);
  ASSERT_TRUE(r.ok());
  Camera cam;
  cam.name = "stuck";
  cam.eye = cam.look_at = Vec3d(0.0);
  auto im = (*r)->Render(cam, scene::RestState(p.s.scene));
  ASSERT_FALSE(im.ok());
  EXPECT_EQ(im.status().message(), "render: camera 'stuck' looks at its own eye point");
  AttentionSet wrong;
  wrong.textures.resize(3);
  EXPECT_NE((*r)->SetAttention(&wrong, 0).message().find("3 textures for 1 targets"), std::string::npos);
}

// The supermarket from the automatic scene camera, against the checked-in picture. After a change
// to the shading, REGARD_UPDATE_REFERENCES=1 writes the new reference (look at it before
// committing it).
TEST(Renderer, TheSupermarketLooksAsItsReferencePicture) {
  const std::string glb = (testing::TempDir() / "render_shelf.glb").string();
  scene::SupermarketOptions so;
  so.products = 24, so.bays = 1, so.shelves = 4, so.seed = 3;
  ASSERT_TRUE(scene::WriteSupermarket(so, glb).ok());
  Scene s;
  s.scene = *scene::LoadScene(glb);
  s.Finish({"product_*"});
  scene::LookOptions lo;
  lo.count = 150;
  lo.seed = 5;
  std::vector<int> nodes;
  for (const scene::Target& t : s.targets.targets) nodes.push_back(t.nodes[0]);
  const std::vector<ViewingEvent> looks = scene::SimulateLooks(s.scene, *s.caster, nodes, lo);
  ASSERT_GT(looks.size(), 100u);
  BakeOptions bo;
  bo.resolution = 64;
  bo.visibility = Visibility::kNone;
  bo.jobs = 1;
  auto baker = CpuBaker::Create(s.scene, s.targets, &*s.caster, nullptr, bo);
  ASSERT_TRUE(baker.ok());
  AttentionSet set;
  baker->Bake(looks, &set);
  RenderOptions o;
  o.width = 240, o.height = 160;
  auto r = Renderer::Create(s.scene, s.targets, o);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_TRUE((*r)->warnings().empty());
  ASSERT_TRUE((*r)->SetAttention(&set, 0).ok());
  const scene::SceneState rest = scene::RestState(s.scene);
  const std::vector<Camera> cams = AutoCameras(s.scene, s.targets, rest, &set, 1.5, 0);
  ASSERT_EQ(cams.size(), 1u);
  auto im = (*r)->Render(cams[0], rest);
  ASSERT_TRUE(im.ok()) << im.status().ToString();
  const std::string got = (testing::TempDir() / "supermarket_render.png").string();
  ASSERT_TRUE(WriteRenderPng(*im, got).ok());
  const std::string reference = (testing::SourceDir() / "heatmap/testdata/supermarket_render.png").string();
  if (const char* u = std::getenv("REGARD_UPDATE_REFERENCES"); u && std::string(u) == "1") {
    std::filesystem::copy_file(got, reference, std::filesystem::copy_options::overwrite_existing);
    GTEST_SKIP() << "wrote " << reference;
  }
  auto want = ReadRenderPng(reference);
  ASSERT_TRUE(want.ok()) << want.status().ToString();
  // Rasterizers differ at edges and in their multisample patterns; the picture must not.
  auto d = CompareImages(*im, *want, 32);
  ASSERT_TRUE(d.ok()) << d.status().ToString();
  EXPECT_LT(d->mean_abs, 2.0) << "this run's picture: " << got;
  EXPECT_LT(d->share_over, 0.02) << "this run's picture: " << got;
  // And the picture is not blank: the heat map's colours are in it, and only they (the scene is
  // grey under a heat map).
  std::size_t coloured = 0;
  for (std::size_t i = 0; i < im->rgba.size(); i += 4)
    coloured += std::abs(im->rgba[i] - im->rgba[i + 2]) > 40;  // viridis, not grey
  EXPECT_GT(coloured, im->rgba.size() / 4 / 100);              // 1.9 % when the reference was made
  ASSERT_TRUE((*r)->SetAttention(nullptr, 0).ok());
  auto plain = (*r)->Render(cams[0], rest);
  ASSERT_TRUE(plain.ok());
  std::size_t labels = 0;
  for (std::size_t i = 0; i < plain->rgba.size(); i += 4)
    labels += std::abs(plain->rgba[i] - plain->rgba[i + 2]) > 40;  // the products' own colours
  EXPECT_GT(labels, 2 * coloured);  // 1,799 against 717 when the reference was made
}

}  // namespace
}  // namespace regard::heatmap
