// The gl baker against the cpu baker: the same closed form, the same occlusion, the same moving
// object, and per-texel agreement on the supermarket. On llvmpipe here, on a GPU where there is one.
#include "gl/baker.h"

#include <gtest/gtest.h>

#include "regard/scene/shapes.h"
#include "regard/scene/synth.h"
#include "regard/testing/support.h"
#include "test_scenes.h"

namespace regard::heatmap {
namespace {

using test_scenes::Look;
using test_scenes::RelativeL1;
using Scene = test_scenes::Bench;

AttentionSet Bake(Backend backend, Scene& s, const std::vector<ViewingEvent>& events, BakeOptions o,
                  const scene::Motion* motion = nullptr) {
  auto baker = MakeBaker(backend, s.scene, s.targets, &*s.caster, motion, o);
  EXPECT_TRUE(baker.ok()) << baker.status().ToString();
  AttentionSet set;
  if (baker.ok()) (*baker)->Bake(events, &set);
  return set;
}

TEST(GlBaker, OneEventOnAPlaneMatchesTheCpuBakerTexelByTexel) {
  for (Visibility v : {Visibility::kNone, Visibility::kShadowMap}) {
    SCOPED_TRACE(ToString(v));
    Scene s;
    scene::AddNode(&s.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
    s.Finish({"plane"});
    BakeOptions o;
    o.visibility = v;
    const std::vector<ViewingEvent> e = {Look(Vec3d(0.1, -0.05, -1), 0.25)};
    const AttentionSet cpu = Bake(Backend::kCpu, s, e, o), gpu = Bake(Backend::kGl, s, e, o);
    ASSERT_EQ(gpu.textures.size(), 1u);
    std::size_t both = 0;
    double worst = 0;
    for (int j = 0; j < 512; ++j)
      for (int i = 0; i < 512; ++i) {
        const double a = cpu.textures[0].At(i, j), b = gpu.textures[0].At(i, j);
        // Texels whose centre lies within float round-off of the 3σ cut may fall either side of it.
        if ((a == 0) != (b == 0)) {
          EXPECT_LT(std::max(a, b), 0.25 * std::exp(-4.5) * 1.001) << i << "," << j;
          continue;
        }
        if (a == 0) continue;
        ++both;
        worst = std::max(worst, std::abs(a - b) / a);
      }
    EXPECT_GT(both, 2200u);  // π (3σ · 512)² ≈ 2,270 texels
    // GLSL's exp may be 3 + 2|x| ulp off (x ≤ 4.5: 12 ulp, 7e-7), and the GPU evaluates the
    // Gaussian at interpolated float positions: 1e-5.
    EXPECT_LT(worst, 1e-5);
  }
}

TEST(GlBaker, AWallBlocksEverythingAndALatticeLetsThroughWhatEitherEyeSees) {
  BakeOptions o;
  o.visibility = Visibility::kShadowMap;
  {
    Scene s;
    scene::AddNode(&s.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
    scene::AddNode(&s.scene, scene::Rectangle(2, 2), "wall", Vec3d(0, 0, -0.5));
    s.Finish({"plane"});
    EXPECT_EQ(Bake(Backend::kGl, s, {Look(Vec3d(0, 0, -1))}, o).textures[0].Sum(), 0.0);
    BakeOptions none = o;
    none.visibility = Visibility::kNone;
    EXPECT_GT(Bake(Backend::kGl, s, {Look(Vec3d(0, 0, -1))}, none).textures[0].Sum(), 1.0);
  }
  auto at_p = [&](bool left_bar, bool right_bar) {
    Scene s;
    scene::AddNode(&s.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
    if (left_bar) scene::AddNode(&s.scene, scene::Rectangle(0.004, 1), "bar L", Vec3d(-0.01575, 0, -0.5));
    if (right_bar) scene::AddNode(&s.scene, scene::Rectangle(0.004, 1), "bar R", Vec3d(0.01575, 0, -0.5));
    s.Finish({"plane"});
    return Bake(Backend::kGl, s, {Look(Vec3d(0, 0, -1))}, o).textures[0].At(256, 256);
  };
  const double open = at_p(false, false);
  EXPECT_GT(open, 0.19);
  EXPECT_NEAR(at_p(true, false), open, 1e-6 * open);
  EXPECT_NEAR(at_p(false, true), open, 1e-6 * open);
  EXPECT_EQ(at_p(true, true), 0.0);
}

TEST(GlBaker, AttentionStaysOnTheSurfaceOfAMovingObject) {
  Scene s;
  const int lid = scene::AddNode(&s.scene, scene::Rectangle(0.3, 0.3), "lid", Vec3d(0, 0, -1));
  s.Finish({"lid"});
  scene::Motion m;
  const Rigid3d a{Quatd(1, 0, 0, 0), Vec3d(0, 0, -1)};
  const Rigid3d c{glm::angleAxis(kPi / 2, Vec3d(0, 0, 1)), Vec3d(-1, 0.2, -1.5)};
  m.tracks.push_back(scene::PoseTrack{lid, {0, FromSeconds(0.9), FromSeconds(1)}, {a, a, c}});
  const Vec3d spot(0.1, 0, 0);
  ViewingEvent first = Look(a * spot), second = Look(c * spot);
  second.start = FromSeconds(2);
  BakeOptions o;
  o.visibility = Visibility::kShadowMap;
  const AttentionSet cpu = Bake(Backend::kCpu, s, {first, second}, o, &m),
                     gpu = Bake(Backend::kGl, s, {first, second}, o, &m);
  EXPECT_LT(RelativeL1(cpu, gpu), 1e-4);
  EXPECT_GT(gpu.textures[0].Sum(), 1.0);
}

TEST(GlBaker, AgreesWithTheCpuBakerOnTheSupermarketBehindAFence) {
  // 200 looks at 40 products (64² each) behind a fence: the gl baker's depth maps against the cpu
  // baker's exact rays, within the 1 % the cpu's own depth maps keep (CpuBaker tests).
  scene::SupermarketOptions so;
  so.bays = 2;
  so.products = 40;
  so.occluder = scene::Occluder::kFence;
  const std::string path = (testing::TempDir() / "shelf.glb").string();
  ASSERT_TRUE(scene::WriteSupermarket(so, path).ok());
  Scene s;
  s.scene = *scene::LoadScene(path);
  s.Finish({"product_*"});
  std::vector<int> nodes;
  for (const scene::Target& t : s.targets.targets) nodes.push_back(t.nodes[0]);
  scene::LookOptions lo;
  lo.count = 200;
  const std::vector<ViewingEvent> looks = scene::SimulateLooks(s.scene, *s.caster, nodes, lo);
  BakeOptions o;
  o.resolution = 64;
  BakeOptions exact = o;
  o.visibility = Visibility::kShadowMap;
  const AttentionSet reference = Bake(Backend::kCpu, s, looks, exact), gpu = Bake(Backend::kGl, s, looks, o);
  const double l1 = RelativeL1(reference, gpu);
  std::printf("gl (shadow maps) against cpu (exact rays): relative L1 %.4f %%\n", 100 * l1);
  EXPECT_LT(l1, 0.01);
  BakeOptions none = o;
  none.visibility = Visibility::kNone;
  EXPECT_GT(RelativeL1(reference, Bake(Backend::kGl, s, looks, none)), 0.05);  // the fence matters
}

TEST(GlBaker, ProgressCountsEveryEventItWasGivenOnce) {
  Scene s;
  scene::AddNode(&s.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  s.Finish({"plane"});
  std::vector<ViewingEvent> looks;
  for (int i = 0; i < 100; ++i) looks.push_back(Look(Vec3d(0.3 * std::sin(1.7 * i), 0.3 * std::cos(2.3 * i), -1)));
  looks.push_back(Look(Vec3d(0, 0, -1)));
  looks.back().type = EventKind::kSaccade;
  BakeOptions o;
  o.resolution = 64;
  o.visibility = Visibility::kShadowMap;
  auto baker = MakeBaker(Backend::kGl, s.scene, s.targets, &*s.caster, nullptr, o);
  ASSERT_TRUE(baker.ok()) << baker.status().ToString();
  std::size_t counted = 0, calls = 0;
  (*baker)->SetProgress([&](std::size_t n) { counted += n, ++calls; });
  AttentionSet set;
  EXPECT_EQ((*baker)->Bake(looks, &set).events, 100u);
  EXPECT_EQ(counted, 101u);
  EXPECT_GE(calls, 100u / 16);
}

TEST(GlBaker, WhatItDoesNotBakeIsNamedAndAutoFallsBack) {
  Scene s;
  scene::AddNode(&s.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  s.Finish({"plane"});
  BakeOptions exact;  // exact visibility: rays, the cpu's
  auto gl = MakeBaker(Backend::kGl, s.scene, s.targets, &*s.caster, nullptr, exact);
  ASSERT_FALSE(gl.ok());
  EXPECT_NE(gl.status().message().find("use --visibility shadowmap, or --backend cpu"), std::string::npos);
  std::string note;
  auto chosen = MakeBaker(Backend::kAuto, s.scene, s.targets, &*s.caster, nullptr, exact, &note);
  ASSERT_TRUE(chosen.ok());
  EXPECT_EQ((*chosen)->backend(), "cpu");
  EXPECT_EQ(note.rfind("baking on the cpu: ", 0), 0u) << note;
  BakeOptions maps;
  maps.visibility = Visibility::kShadowMap;
  auto gpu = MakeBaker(Backend::kAuto, s.scene, s.targets, &*s.caster, nullptr, maps, &note);
  ASSERT_TRUE(gpu.ok());
  EXPECT_EQ((*gpu)->backend().rfind("gl (", 0), 0u);
  Backend b;
  EXPECT_TRUE(ParseBackend("auto", &b));
  EXPECT_EQ(b, Backend::kAuto);
  EXPECT_FALSE(ParseBackend("vulkan", &b));
}

}  // namespace
}  // namespace regard::heatmap
