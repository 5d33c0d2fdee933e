// Cameras chosen from the attention, and comparing pictures (no OpenGL needed).
#include "regard/heatmap/render.h"

#include <gtest/gtest.h>

#include "regard/scene/shapes.h"
#include "test_scenes.h"

namespace regard::heatmap {
namespace {

using test_scenes::Look;
using Scene = test_scenes::Bench;

double AngleDeg(const Vec3d& a, const Vec3d& b) {
  return glm::degrees(std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0)));
}

TEST(AutoCameras, FrameTheAttendedSpotFromTheSideItWasSeenFrom) {
  Scene s;
  scene::AddNode(&s.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));  // faces +z
  s.Finish({"plane"});
  BakeOptions o;
  o.resolution = 128;
  auto baker = CpuBaker::Create(s.scene, s.targets, &*s.caster, nullptr, o);
  ASSERT_TRUE(baker.ok());
  AttentionSet set;
  baker->Bake({Look(Vec3d(0.2, -0.1, -1), 0.5)}, &set);
  const scene::SceneState rest = scene::RestState(s.scene);
  const std::vector<Camera> c = AutoCameras(s.scene, s.targets, rest, &set, 1.6, 3);
  ASSERT_EQ(c.size(), 2u);  // the scene, and the one attended target
  EXPECT_EQ(c[0].name, "scene");
  EXPECT_EQ(c[1].name, "plane");
  // Both look at the spot (σ = 17 mm at 1 m; the texels with ≥ 1 % of the top lie within 3σ).
  for (const Camera& k : c) {
    EXPECT_NEAR(k.look_at.x, 0.2, 0.01) << k.name;
    EXPECT_NEAR(k.look_at.y, -0.1, 0.01) << k.name;
    EXPECT_NEAR(k.look_at.z, -1.0, 1e-6) << k.name;
  }
  // The scene camera from in front, raised 15°; the target's straight on, close enough that the
  // spot (texels with ≥ 5 % of the top: within 2.45σ; sampled on a 64² grid, so ± 1/64 m) with
  // 1 cm and 6 % of its size around it fills the picture's height.
  EXPECT_NEAR(AngleDeg(c[0].eye - c[0].look_at, Vec3d(0, 0, 1)), 15.0, 0.01);
  EXPECT_GT(c[0].eye.y, c[0].look_at.y);
  EXPECT_NEAR(AngleDeg(c[1].eye - c[1].look_at, Vec3d(0, 0, 1)), 0.0, 0.01);
  const double d = glm::distance(c[1].eye, c[1].look_at);
  const double half_height = d * std::tan(glm::radians(c[1].fov_y_deg / 2));
  const double spot = 2.45 * std::tan(glm::radians(1.0)) * glm::length(Vec3d(0.2, -0.1, -1));
  EXPECT_GT(half_height, 1.12 * (spot - 1.0 / 64) + 0.01);
  EXPECT_LT(half_height, 1.12 * (spot + 1.0 / 64) + 0.01);

  // Without attention: every target, from +z.
  const std::vector<Camera> plain = AutoCameras(s.scene, s.targets, rest, nullptr, 1.6, 3);
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_NEAR(plain[0].look_at.x, 0.0, 0.01);
  EXPECT_NEAR(plain[0].look_at.y, 0.0, 0.01);
  EXPECT_GT(plain[0].eye.z, 0.0);
  // From +z itself, raised 15° (not the mean normal of the texels, which weighs nothing here).
  const double raise = glm::radians(15.0);
  EXPECT_NEAR(AngleDeg(plain[0].eye - plain[0].look_at, Vec3d(0, std::sin(raise), std::cos(raise))), 0.0,
              0.01);
}

TEST(AutoCameras, LookAtTheInsideOfASphereFromWithin) {
  Scene s;
  scene::AddNode(&s.scene, scene::UvSphere(5, 48, 24, /*inward=*/true), "video", Vec3d(0.0));
  s.Finish({"video"});
  BakeOptions o;
  o.resolution = 256;
  o.visibility = Visibility::kNone;
  auto baker = CpuBaker::Create(s.scene, s.targets, &*s.caster, nullptr, o);
  ASSERT_TRUE(baker.ok());
  AttentionSet set;
  baker->Bake({Look(Vec3d(0, 0, -5), 0.5)}, &set);
  ASSERT_GT(set.textures[0].Sum(), 0.0);
  const std::vector<Camera> c = AutoCameras(s.scene, s.targets, scene::RestState(s.scene), &set, 1.6, 1);
  ASSERT_EQ(c.size(), 2u);
  for (const Camera& k : c) {
    EXPECT_LT(glm::length(k.eye), 5.0) << k.name;  // inside, where the viewer was
    EXPECT_LT(AngleDeg(k.look_at - k.eye, Vec3d(0, 0, -1)), 16.0) << k.name;
  }
}

TEST(CompareImages, CountsThePixelsThatDiffer) {
  RenderImage a, b;
  a.width = b.width = 4, a.height = b.height = 2;
  a.rgba.assign(32, 100);
  b = a;
  b.rgba[0] = 130;  // pixel 0: one channel 30 off
  b.rgba[5] = 105;  // pixel 1: 5 off
  auto d = CompareImages(a, b, 10);
  ASSERT_TRUE(d.ok());
  EXPECT_DOUBLE_EQ(d->share_over, 1.0 / 8);
  EXPECT_DOUBLE_EQ(d->mean_abs, 35.0 / 24);
  b.width = 8, b.height = 1;
  EXPECT_FALSE(CompareImages(a, b, 10).ok());
}

}  // namespace
}  // namespace regard::heatmap
