#include "regard/heatmap/bake.h"

#include <gtest/gtest.h>

#include <atomic>
#include <functional>
#include <optional>

#include "regard/heatmap/cpu_baker.h"
#include "regard/scene/shapes.h"
#include "regard/scene/synth.h"
#include "regard/scene/targets.h"
#include "regard/testing/support.h"
#include "runs.h"
#include "test_scenes.h"
#include "texel_surface.h"

namespace regard::heatmap {
namespace {

using internal::AutoResolution;
using internal::BuildTexelSurface;
using internal::CoverageOf;
using internal::TexelSurface;
using test_scenes::Bench;
using test_scenes::Look;
using test_scenes::RelativeL1;

TEST(CpuBaker, OneEventOnAPlaneMatchesTheClosedForm) {
  // A 1 m square at z = -1 facing the viewer, UVs = (x + 0.5, y + 0.5): texel (i, j) at 512² lies at
  // ((i + 0.5)/512 - 0.5, (j + 0.5)/512 - 0.5, -1). σ = |p - eye| · tan 1°.
  // Each visibility mode (texels settled block by block with none and shadow maps, one by one with
  // exact rays) gives the same closed form here: nothing hides any part of the plane.
  for (Visibility v : {Visibility::kExact, Visibility::kNone, Visibility::kShadowMap}) {
    SCOPED_TRACE(ToString(v));
    Bench b;
    scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
    b.Finish({"plane"});
    BakeOptions o;
    o.visibility = v;
    auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, o);
    ASSERT_TRUE(baker.ok()) << baker.status().message();
    const Vec3d p(0.1, -0.05, -1);
    AttentionSet set;
    BakeStats st = baker->Bake({Look(p, 0.25)}, &set);
    EXPECT_EQ(st.baked, 1u);
    if (v != Visibility::kExact) {
      EXPECT_GT(st.blocks_whole, st.blocks_per_texel);
    }
    const double sigma = glm::length(p) * std::tan(DegToRad(1.0));
    const AttentionTexture& t = set.textures[0];
    std::size_t nonzero = 0;
    double worst = 0;
    for (int j = 0; j < 512; ++j)
      for (int i = 0; i < 512; ++i) {
        const Vec3d x((i + 0.5) / 512 - 0.5, (j + 0.5) / 512 - 0.5, -1);
        const double r2 = glm::dot(x - p, x - p);
        const double want = r2 <= 9 * sigma * sigma ? 0.25 * std::exp(-r2 / (2 * sigma * sigma)) : 0.0;
        const double got = t.At(i, j);
        if (want == 0) {
          ASSERT_EQ(got, 0.0) << i << "," << j;
          continue;
        }
        ++nonzero;
        worst = std::max(worst, std::abs(got - want) / want);
      }
    EXPECT_LT(worst, 1e-5);
    // The disc of radius 3σ = 5.2 cm covers π·(3σ·512)² ≈ 2,270 texels.
    EXPECT_NEAR(static_cast<double>(nonzero), kPi * std::pow(3 * sigma * 512, 2), 40);
    EXPECT_NEAR(o.model.DroppedMass(), std::exp(-4.5), 1e-15);
  }
}

class Visibilities : public ::testing::TestWithParam<Visibility> {
 protected:
  BakeOptions Options() const {
    BakeOptions o;
    o.visibility = GetParam();
    return o;
  }
};

TEST_P(Visibilities, AWallBlocksEverythingABackFaceGetsNothing) {
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  scene::AddNode(&b.scene, scene::Rectangle(2, 2), "wall", Vec3d(0, 0, -0.5));
  b.Finish({"plane"});
  auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, Options());
  AttentionSet set;
  BakeStats st = baker->Bake({Look(Vec3d(0, 0, -1))}, &set);
  EXPECT_EQ(st.texel_updates, 0u);
  if (GetParam() == Visibility::kExact) {
    EXPECT_GT(st.visibility_rays, 1000u);
  } else {
    EXPECT_EQ(st.shadow_maps, 2u);  // one per eye
  }
  // Without the visibility test the same event paints through the wall.
  BakeOptions none;
  none.visibility = Visibility::kNone;
  auto blind = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, none);
  AttentionSet painted;
  EXPECT_GT(blind->Bake({Look(Vec3d(0, 0, -1))}, &painted).texel_updates, 1000u);
  // The plane turned away from the viewer: its front faces -Z, so the eyes see its back.
  Bench back;
  const int n = scene::AddNode(&back.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  back.scene.nodes[n].rotation = glm::angleAxis(kPi, Vec3d(0, 1, 0));
  back.Finish({"plane"});
  auto bb = CpuBaker::Create(back.scene, back.targets, &*back.caster, nullptr, Options());
  AttentionSet none_set;
  EXPECT_EQ(bb->Bake({Look(Vec3d(0, 0, -1))}, &none_set).texel_updates, 0u);
}

TEST_P(Visibilities, ALatticeLetsThroughWhatEitherEyeSees) {
  // Thin vertical bars at z = -0.5, each on one eye's line of sight to p = (0, 0, -1): a bar before
  // the left eye alone leaves the point seen by the right eye; bars before both hide it.
  auto bake = [&](bool left_bar, bool right_bar) {
    Bench b;
    scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
    if (left_bar) scene::AddNode(&b.scene, scene::Rectangle(0.004, 1), "bar L", Vec3d(-0.01575, 0, -0.5));
    if (right_bar) scene::AddNode(&b.scene, scene::Rectangle(0.004, 1), "bar R", Vec3d(0.01575, 0, -0.5));
    b.Finish({"plane"});
    auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, Options());
    AttentionSet set;
    baker->Bake({Look(Vec3d(0, 0, -1))}, &set);
    return set.textures[0].At(256, 256);  // the texel at p
  };
  const double open = bake(false, false);
  EXPECT_GT(open, 0.19);
  EXPECT_DOUBLE_EQ(bake(true, false), open);
  EXPECT_DOUBLE_EQ(bake(false, true), open);
  EXPECT_EQ(bake(true, true), 0.0);
}

INSTANTIATE_TEST_SUITE_P(ExactAndShadowMap, Visibilities,
                         ::testing::Values(Visibility::kExact, Visibility::kShadowMap),
                         [](const ::testing::TestParamInfo<Visibility>& i) {
                           return std::string(ToString(i.param));
                         });

// A texel's surface: a 2 m × 0.5 m rectangle over the whole UV square is 1 m² in 256² texels; the
// same attention baked at two resolutions holds the same mass (value × texel area), where the
// texel sums differ by the square of the resolutions' ratio.
TEST(TexelSurface, BlocksOf64SlotsHoldExactlyTheTexelsAChartCovers) {
  // One triangle, UVs (0, 0), (0.995, 0), (0, 0.995), on the plane z = 0 with (x, y) = 2 · uv, at
  // 100² (not a multiple of 8: blocks at the texture's edge and along the slanted side are partial).
  // Texel (i, j) is covered where its centre lies inside: i + j + 1 ≤ 99.5, i.e. i + j ≤ 98, which
  // 99 · 100 / 2 = 4,950 texels are.
  scene::Mesh m;
  m.positions = {{0, 0, 0}, {1.99f, 0, 0}, {0, 1.99f, 0}};
  m.uv[0] = {{0, 0}, {0.995f, 0}, {0, 0.995f}};
  m.indices = {0, 1, 2};
  m.primitives.push_back(scene::Primitive{0, 1, -1, {true, false}});
  const TexelSurface s = BuildTexelSurface(m, 100);
  EXPECT_EQ(s.texels, 4950u);
  ASSERT_EQ(s.slots(), 64 * s.blocks.size());
  std::size_t covered = 0, partial = 0;
  for (std::size_t b = 0; b < s.blocks.size(); ++b) {
    const TexelSurface::Block& block = s.blocks[b];
    ASSERT_EQ(block.first, 64 * b);
    EXPECT_NE(block.covered, 0u);
    partial += block.covered != ~std::uint64_t{0};
    const std::uint32_t x0 = s.texel[block.first] & 0xFFFF, y0 = s.texel[block.first] >> 16;
    EXPECT_EQ(x0 % 8, 0u);
    EXPECT_EQ(y0 % 8, 0u);
    // Its address: tile (4 a row at 100²) · 16 + its place among the tile's 4 × 4 blocks.
    EXPECT_EQ(block.block, ((y0 / 32) * 4 + x0 / 32) * 16 + (y0 % 32 / 8) * 4 + x0 % 32 / 8);
    for (std::uint32_t q = 0; q < 64; ++q) {
      const std::size_t i = block.first + q;
      const std::uint32_t x = s.texel[i] & 0xFFFF, y = s.texel[i] >> 16;
      // The slots in the order of the texture block's memory: row-major.
      ASSERT_EQ(x, x0 + q % 8);
      ASSERT_EQ(y, y0 + q / 8);
      ASSERT_EQ(internal::TextureBlocks::PlaceInBlock(x, y), q);
      const bool inside = x + y <= 98;
      ASSERT_EQ(s.Covered(i), inside) << x << "," << y;
      if (!inside) {
        EXPECT_TRUE(std::isnan(s.px[i]) && std::isnan(s.nz[i])) << x << "," << y;
        continue;
      }
      ++covered;
      EXPECT_NEAR(s.px[i], 2 * (x + 0.5) / 100, 1e-6);
      EXPECT_NEAR(s.py[i], 2 * (y + 0.5) / 100, 1e-6);
      EXPECT_EQ(s.pz[i], 0.0f);
      EXPECT_EQ(s.nz[i], 1.0f);
    }
  }
  EXPECT_EQ(covered, s.texels);
  // 13 blocks a side (the last 4 texels wide); those the slanted side or the texture's edge cuts.
  EXPECT_GT(partial, 13u);
  const std::vector<std::uint8_t> mask = CoverageOf(s);
  std::size_t in_mask = 0;
  for (int j = 0; j < 100; ++j)
    for (int i = 0; i < 100; ++i) {
      in_mask += mask[static_cast<std::size_t>(j) * 100 + i];
      ASSERT_EQ(mask[static_cast<std::size_t>(j) * 100 + i] != 0, i + j <= 98) << i << "," << j;
    }
  EXPECT_EQ(in_mask, 4950u);
}

// A rectangle whose UVs span the unit square: every texel covered, 28 + 8 + 5 bytes each; a second
// node showing the same mesh adds its texture (13 bytes a texel) but no second surface. MakeBaker
// refuses a bake over its memory before building anything.
TEST(EstimateBakeBytes, IsTheClosedFormAndMakeBakerRefusesWhatCannotFit) {
  scene::Scene s;
  scene::AddNode(&s, scene::Rectangle(1, 1), "wall", Vec3d(0.0));
  auto t = scene::SelectTargets(s, {});
  ASSERT_TRUE(t.ok()) << t.status().message();
  BakeOptions o;
  o.resolution = 1024;
  const double texels = 1024.0 * 1024.0;
  EXPECT_EQ(EstimateBakeBytes(s, *t, o), static_cast<std::uint64_t>(41 * texels));
  s.nodes.push_back(s.nodes[0]);
  s.nodes.back().name = "wall2";
  s.roots.push_back(1);
  t = scene::SelectTargets(s, {});
  ASSERT_EQ(t->targets.size(), 2u);
  EXPECT_EQ(EstimateBakeBytes(s, *t, o), static_cast<std::uint64_t>((41 + 13) * texels));
  o.max_memory_bytes = static_cast<std::uint64_t>(54 * texels) - 1;
  auto refused = MakeBaker(Backend::kCpu, s, *t, nullptr, nullptr, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find(
                "bake: 2 target(s) at 1024² need about 0.1 GB, more than the 0.1 GB allowed"),
            std::string::npos)
      << refused.status().message();
  o.max_memory_bytes += 1;
  o.visibility = Visibility::kNone;
  EXPECT_TRUE(MakeBaker(Backend::kCpu, s, *t, nullptr, nullptr, o).ok());
  EXPECT_GT(AvailableMemoryBytes(), std::uint64_t{1} << 28);
}

TEST(TexelArea, MakesTexelSumsOfDifferentResolutionsCompare) {
  const scene::Mesh plane = scene::Rectangle(2, 0.5);
  EXPECT_DOUBLE_EQ(TexelArea(plane, 256), 1.0 / (256.0 * 256.0));
  Bench s;
  scene::AddNode(&s.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  s.Finish({"plane"});
  double mass[2], sum[2];
  for (int i = 0; i < 2; ++i) {
    BakeOptions o;
    o.resolution = i == 0 ? 128 : 512;
    o.visibility = Visibility::kNone;
    auto baker = CpuBaker::Create(s.scene, s.targets, &*s.caster, nullptr, o);
    ASSERT_TRUE(baker.ok());
    AttentionSet set;
    baker->Bake({Look(Vec3d(0.05, 0.02, -1), 0.4)}, &set);
    sum[i] = set.textures[0].Sum();
    mass[i] = sum[i] * TexelArea(s.scene.meshes[0], o.resolution);
  }
  EXPECT_NEAR(sum[1] / sum[0], 16.0, 0.1);
  // The closed form: 0.4 s · 2πσ² · (1 − e^(−k²/2)), σ = tan 1° at 1 m (the plane is flat).
  const double sigma = std::tan(DegToRad(1.0)) * std::sqrt(1 + 0.05 * 0.05 + 0.02 * 0.02);
  const double want = 0.4 * 2 * kPi * sigma * sigma * (1 - std::exp(-4.5));
  EXPECT_NEAR(mass[0], want, 0.02 * want);
  EXPECT_NEAR(mass[1], want, 0.005 * want);
}

// A synthetic shelf written and loaded again, every product a target, and `looks` simulated
// fixations on its products; false where a step fails.
struct Shelf {
  scene::Shelf s;

  bool Make(const scene::SupermarketOptions& so, std::size_t looks_count, const std::string& file) {
    scene::LookOptions lo;
    lo.count = looks_count;
    auto made = scene::MakeShelf(so, lo, (testing::TempDir() / file).string());
    if (made.ok()) s = std::move(*made);
    return made.ok();
  }
  AttentionSet Bake(const BakeOptions& o) {
    auto baker = CpuBaker::Create(s.scene, s.targets, &*s.caster, nullptr, o);
    AttentionSet set;
    baker->Bake(s.looks, &set);
    return set;
  }
};

TEST(CpuBaker, ShadowMapsAgreeWithExactRaysOnTheSupermarket) {
  // 300 looks at 60 products (128² each) of a synthetic shelf, with and without a fence or a
  // lattice 25 cm in front: the shadow maps (64², 128² for the lattice of 2 cm bars 15 cm apart)
  // stay within 1% of the exact rays; leaving out visibility does not (the test can fail).
  for (scene::Occluder occ : {scene::Occluder::kNone, scene::Occluder::kFence, scene::Occluder::kLattice}) {
    scene::SupermarketOptions so;
    so.bays = 2;
    so.products = 60;
    so.triangles = 100'000;
    so.occluder = occ;
    Shelf shelf;
    ASSERT_TRUE(shelf.Make(so, 300, "shelf_vis.glb"));
    auto bake = [&](Visibility v, int map, int jobs = 0) {
      BakeOptions o;
      o.resolution = 128;
      o.visibility = v;
      o.shadow_map_resolution = map;
      o.jobs = jobs;
      return shelf.Bake(o);
    };
    const AttentionSet exact = bake(Visibility::kExact, 64);
    const AttentionSet maps = bake(Visibility::kShadowMap, occ == scene::Occluder::kLattice ? 128 : 64);
    const double l1 = RelativeL1(exact, maps);
    EXPECT_LT(l1, 0.01) << scene::ToString(occ);
    EXPECT_GT(l1, 0.0) << scene::ToString(occ);  // not the same computation
    if (occ != scene::Occluder::kNone) {
      EXPECT_GT(RelativeL1(exact, bake(Visibility::kNone, 64)), 0.05) << scene::ToString(occ);
    } else {
      // One thread or two: the same sums to round-off.
      EXPECT_LT(RelativeL1(bake(Visibility::kShadowMap, 64, 1), maps), 1e-6);
    }
  }
}

TEST(CpuBaker, ShadowMapsAgreeWithExactRaysBehindAFenceOnFineTextures) {
  // regard bench's visibility case: 40 products at 256² behind a fence of 2 cm bars, 400 looks.
  // Finer textures than above put more texels near the bars' silhouettes: filling in the
  // silhouette of an occluder in front of the support (as the maps do for a target's outline
  // against nothing) put this at 1.15 %.
  scene::SupermarketOptions so;
  so.bays = 2;
  so.products = 40;
  so.triangles = 100'000;
  so.occluder = scene::Occluder::kFence;
  so.label_resolution = 32;
  Shelf shelf;
  ASSERT_TRUE(shelf.Make(so, 400, "shelf_fence_fine.glb"));
  BakeOptions o;
  o.resolution = 256;
  o.visibility = Visibility::kExact;
  const AttentionSet exact = shelf.Bake(o);
  o.visibility = Visibility::kShadowMap;
  EXPECT_LT(RelativeL1(exact, shelf.Bake(o)), 0.01);
}

TEST(CpuBaker, ADepthUncertaintyStretchesTheGaussianAlongTheLineOfSight) {
  // A 1 m square tilted 45° about x at z = -1, looked at in its centre along -z with a vergence depth
  // σ of 2σ: σ∥² = 5σ², so the kernel's exponent loses 80 % of (Δ·g)², which on this plane is y²/2
  // for the plane's own y. Closed form per texel, as for the untilted plane; without the option the
  // same event is isotropic.
  Bench b;
  const int n = scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  const Quatd tilt = glm::angleAxis(kPi / 4, Vec3d(1, 0, 0));
  b.scene.nodes[n].rotation = tilt;
  b.Finish({"plane"});
  const Vec3d p(0, 0, -1), g(0, 0, -1);
  const double sigma = std::tan(DegToRad(1.0));
  ViewingEvent e = Look(p, 0.25);
  e.depth_sigma_m = 2 * sigma;
  for (bool along : {true, false}) {
    BakeOptions o;
    o.model.along_depth = along;
    auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, o);
    AttentionSet set;
    baker->Bake({e}, &set);
    const double c = along ? 0.8 : 0.0, rim = 9 * sigma * sigma;
    double worst = 0;
    std::size_t nonzero = 0;
    for (int j = 0; j < 512; ++j)
      for (int i = 0; i < 512; ++i) {
        const Vec3d x = tilt * Vec3d((i + 0.5) / 512 - 0.5, (j + 0.5) / 512 - 0.5, 0) + Vec3d(0, 0, -1);
        const double a = glm::dot(x - p, g), q = glm::dot(x - p, x - p) - c * a * a;
        const double got = set.textures[0].At(i, j);
        if (std::abs(q - rim) < 1e-5 * rim) continue;  // on the rim, float and double may differ
        if (q > rim) {
          ASSERT_EQ(got, 0.0) << i << "," << j;
          continue;
        }
        const double want = 0.25 * std::exp(-q / (2 * sigma * sigma));
        ++nonzero;
        worst = std::max(worst, std::abs(got - want) / want);
      }
    EXPECT_LT(worst, 1e-5) << along;
    // The support on the plane: a disc of radius 3σ, or with the depth σ an ellipse 3σ across and
    // 3σ / √(1 − 0.8 / 2) = 3.87σ along the tilt; 512² texels per m².
    const double area = kPi * 9 * sigma * sigma / (along ? std::sqrt(0.6) : 1.0);
    EXPECT_NEAR(static_cast<double>(nonzero), area * 512 * 512, 0.02 * area * 512 * 512) << along;
  }
}

TEST(CpuBaker, DepthOfFocusTheGaussianSparesTheBackgroundTheConePaintsIt) {
  // The paper's figure 3: a fixation on a 2 cm card at 0.5 m in front of a wall at 2 m.
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(0.02, 0.02), "card", Vec3d(0, 0, -0.5));
  scene::AddNode(&b.scene, scene::Rectangle(2, 2), "wall", Vec3d(0, 0, -2));
  b.Finish({"card", "wall"});
  const std::vector<ViewingEvent> events = {Look(Vec3d(0, 0, -0.5))};
  auto gauss = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, BakeOptions{});
  AttentionSet g;
  gauss->Bake(events, &g);
  ASSERT_EQ(g.names[1], "wall");
  EXPECT_GT(g.textures[0].Sum(), 0.0);
  EXPECT_EQ(g.textures[1].Sum(), 0.0);
  BakeOptions cone;
  cone.model.kernel = Kernel::kCone;
  auto c = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, cone);
  AttentionSet cs;
  c->Bake(events, &cs);
  EXPECT_GT(cs.textures[0].Sum(), 0.0);
  EXPECT_GT(cs.textures[1].Sum(), 0.0);  // the ring of wall around the card's silhouette
}

TEST(CpuBaker, AttentionStaysOnTheSurfaceOfAMovingObject) {
  // A box lid (a 0.3 m square) looked at 10 cm right of and 1 cm above its centre (between texel
  // centres neither way: the peak is one texel, not a tie); then carried 1 m to the left and
  // turned 90° about the view axis, and looked at on the same spot of its surface: both events land
  // on the same texels. A world-fixed accumulation (the first event's world point again) misses it.
  Bench b;
  const int lid = scene::AddNode(&b.scene, scene::Rectangle(0.3, 0.3), "lid", Vec3d(0, 0, -1));
  b.Finish({"lid"});
  scene::Motion m;
  const Rigid3d a{Quatd(1, 0, 0, 0), Vec3d(0, 0, -1)};
  const Rigid3d c{glm::angleAxis(kPi / 2, Vec3d(0, 0, 1)), Vec3d(-1, 0.2, -1.5)};
  m.tracks.push_back(scene::PoseTrack{lid, {0, FromSeconds(1)}, {a, a}});
  m.tracks.back().time = {0, FromSeconds(0.9), FromSeconds(1)};
  m.tracks.back().world_from_node = {a, a, c};
  auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, &m, BakeOptions{});
  const Vec3d spot(0.1, 0.01, 0);  // on the lid, in its own frame
  ViewingEvent first = Look(a * spot), second = Look(c * spot), world_fixed = Look(a * spot);
  first.start = 0;
  second.start = world_fixed.start = FromSeconds(2);
  AttentionSet one, both, fixed;
  baker->Bake({first}, &one);
  baker->Bake({first, second}, &both);
  baker->Bake({world_fixed}, &fixed);
  // The second event is seen from farther away (σ grows with distance), so compare where each peaks:
  // the texel of the spot, (0.1 / 0.3 + 0.5) · 512 = 426.7 (column 426), (0.01 / 0.3 + 0.5) · 512 = 273.1
  // (row 273).
  auto peak = [](const AttentionTexture& t) {
    int best = -1;
    double v = -1;
    for (int j = 0; j < 512; ++j)
      for (int i = 0; i < 512; ++i)
        if (t.At(i, j) > v) v = t.At(i, j), best = j * 512 + i;
    return best;
  };
  AttentionSet second_only;
  baker->Bake({second}, &second_only);
  EXPECT_EQ(peak(one.textures[0]), peak(second_only.textures[0]));
  EXPECT_EQ(peak(one.textures[0]) % 512, 426);
  EXPECT_EQ(peak(one.textures[0]) / 512, 273);
  EXPECT_NEAR(both.textures[0].Sum(), one.textures[0].Sum() + second_only.textures[0].Sum(), 1e-9);
  EXPECT_EQ(fixed.textures[0].Sum(), 0.0);  // the lid is no longer there
}

TEST(CpuBaker, AMovingSceneBakesTheSameOnOneThreadAsOnTwo) {
  // 40 looks at a lid that moves and turns while a wall slides in front of it now and then; the
  // second thread has a ray caster of its own, posed for its own events.
  Bench b;
  const int lid = scene::AddNode(&b.scene, scene::Rectangle(0.3, 0.3), "lid", Vec3d(0, 0, -1));
  const int wall = scene::AddNode(&b.scene, scene::Rectangle(0.1, 0.5), "wall", Vec3d(0, 0, -0.6));
  b.Finish({"lid"});
  scene::Motion m;
  std::vector<ViewingEvent> looks;
  scene::PoseTrack lid_track{lid, {}, {}}, wall_track{wall, {}, {}};
  for (int i = 0; i < 40; ++i) {
    const Timestamp t = FromSeconds(0.5 * i);
    const Rigid3d pose{glm::angleAxis(0.1 * i, Vec3d(0, 0, 1)), Vec3d(0.02 * i - 0.4, 0, -1)};
    lid_track.time.push_back(t), lid_track.world_from_node.push_back(pose);
    wall_track.time.push_back(t);
    wall_track.world_from_node.push_back(
        Rigid3d{Quatd(1, 0, 0, 0), Vec3d(i % 3 ? 2.0 : 0.6 * (0.02 * i - 0.4), 0, -0.6)});
    ViewingEvent e = Look(pose * Vec3d(0.05, 0.02, 0));
    e.start = t - FromSeconds(0.1);
    looks.push_back(e);
  }
  m.tracks = {lid_track, wall_track};
  AttentionSet sets[2];
  BakeStats stats[2];
  for (int jobs = 1; jobs <= 2; ++jobs) {
    BakeOptions o;
    o.visibility = Visibility::kShadowMap;
    o.jobs = jobs;
    auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, &m, o);
    stats[jobs - 1] = baker->Bake(looks, &sets[jobs - 1]);
  }
  EXPECT_EQ(stats[0].texel_updates, stats[1].texel_updates);
  EXPECT_GT(stats[0].texel_updates, 1000u);
  EXPECT_NEAR(sets[0].textures[0].Sum(), sets[1].textures[0].Sum(), 1e-12 * sets[0].textures[0].Sum());
  // The wall, on the line of sight of every third look, hid most of those.
  AttentionSet open;
  BakeOptions none;
  none.visibility = Visibility::kNone;
  CpuBaker::Create(b.scene, b.targets, &*b.caster, &m, none)->Bake(looks, &open);
  EXPECT_LT(sets[0].textures[0].Sum(), 0.8 * open.textures[0].Sum());
  EXPECT_GT(sets[0].textures[0].Sum(), 0.6 * open.textures[0].Sum());
}

TEST(TexelSurface, ATilesSphereAndConeHoldEveryPointAndNormalOfItsBlocks) {
  // A sphere of 0.2 m at 128²: its tiles' normals spread by up to tens of degrees (the whole bake
  // decides each eye's facing for a tile from these bounds before its blocks').
  const scene::Mesh m = scene::UvSphere(0.2);
  const TexelSurface s = BuildTexelSurface(m, 128);
  ASSERT_FALSE(s.tiles.empty());
  double widest = 0;
  for (const TexelSurface::Tile& t : s.tiles) {
    ASSERT_LT(t.first_block, t.block_end);
    widest = std::max(widest, std::acos(std::clamp(static_cast<double>(t.cos_spread), -1.0, 1.0)));
    EXPECT_NEAR(t.cos_spread * t.cos_spread + t.sin_spread * t.sin_spread, 1.0, 1e-6);
    for (std::uint32_t b = t.first_block; b < t.block_end; ++b)
      for (std::size_t i = s.blocks[b].first; i < s.blocks[b].first + 64; ++i) {
        if (!s.Covered(i)) continue;
        const Vec3f x(s.px[i], s.py[i], s.pz[i]), n(s.nx[i], s.ny[i], s.nz[i]);
        ASSERT_LE(glm::distance(x, t.centre), t.radius);
        ASSERT_GE(glm::dot(n, t.axis), t.cos_spread - 1e-6f);
      }
  }
  EXPECT_GT(widest, DegToRad(10.0));
  EXPECT_LT(widest, DegToRad(90.0));
}

TEST(CpuBaker, ThreadsTakingRunsInAnyOrderGiveTheSameValuesToTheLastBit) {
  // 400 looks spread over one plane, each of its tiles painted by most of the 32 runs that four
  // threads take from the spatial order as they come free: the order in which runs finish changes
  // from bake to bake, the order in which their sets are summed does not. (Summed as they finish,
  // the two bakes differ in the last bits.)
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  b.Finish({"plane"});
  std::vector<ViewingEvent> looks;
  for (int i = 0; i < 400; ++i)
    looks.push_back(Look(Vec3d(0.3 * std::sin(1.7 * i), 0.3 * std::cos(2.3 * i), -1), 0.1 + 0.001 * i));
  BakeOptions o;
  o.resolution = 64;
  o.jobs = 4;
  o.visibility = Visibility::kShadowMap;
  auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, o);
  AttentionSet first, again;
  baker->Bake(looks, &first);
  for (int k = 0; k < 5; ++k) {
    AttentionSet next;
    baker->Bake(looks, &next);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        ASSERT_EQ(first.textures[0].At(x, y), next.textures[0].At(x, y)) << x << ", " << y;
  }
  EXPECT_GT(first.textures[0].Sum(), 0.0);
}

TEST(CpuBaker, ProgressCountsEveryEventItWasGivenOnce) {
  // 403 events, of which a saccade, a blink and a look without a point of regard are left out: the
  // progress hook is told of all 403, on one thread and on four (called from each, side by side).
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  b.Finish({"plane"});
  std::vector<ViewingEvent> looks;
  for (int i = 0; i < 400; ++i)
    looks.push_back(Look(Vec3d(0.3 * std::sin(1.7 * i), 0.3 * std::cos(2.3 * i), -1)));
  looks.push_back(Look(Vec3d(0, 0, -1)));
  looks.back().type = EventKind::kSaccade;
  looks.push_back(Look(Vec3d(0, 0, -1)));
  looks.back().type = EventKind::kBlink;
  looks.push_back(Look(Vec3d(0, 0, -1)));
  looks.back().point_of_regard.reset();
  for (int jobs : {1, 4}) {
    BakeOptions o;
    o.resolution = 64;
    o.jobs = jobs;
    auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, o);
    ASSERT_TRUE(baker.ok());
    std::atomic<std::size_t> counted{0}, calls{0};
    baker->SetProgress([&](std::size_t n) { counted += n, ++calls; });
    AttentionSet set;
    const BakeStats st = baker->Bake(looks, &set);
    EXPECT_EQ(st.events, 400u) << jobs;
    EXPECT_EQ(counted.load(), looks.size()) << jobs;
    EXPECT_GE(calls.load(), 400u / 16) << jobs;  // now and then, not once at the end
  }
}

TEST(RunBounds, RunsCoverEveryEventOnceAndTaperToEightEventsAtTheEnd) {
  // 6,000 events on two threads: 14 runs of 375, then 187, 187, 93, 93, 46, 46, 23, 23, 11, 11 and
  // the last 30 in runs of 8 (8, 8, 8, 6).
  const std::vector<std::size_t> b = internal::RunBounds(6000, 2);
  ASSERT_EQ(b.size(), 29u);
  EXPECT_EQ(b.front(), 0u);
  EXPECT_EQ(b.back(), 6000u);
  for (std::size_t k = 0; k < 14; ++k) EXPECT_EQ(b[k + 1] - b[k], 375u) << k;
  const std::size_t tail[] = {187, 187, 93, 93, 46, 46, 23, 23, 11, 11, 8, 8, 8, 6};
  for (std::size_t k = 0; k < std::size(tail); ++k) EXPECT_EQ(b[15 + k] - b[14 + k], tail[k]) << k;
  // Any count and number of threads: from 0 to the count, no run empty or above an eighth of a
  // thread's share, and the last run no larger than the first.
  for (std::size_t jobs : {1u, 2u, 3u, 16u})
    for (std::size_t count : {1u, 7u, 8u, 9u, 100u, 599u, 600u, 12345u}) {
      const std::vector<std::size_t> r = internal::RunBounds(count, jobs);
      ASSERT_GE(r.size(), 2u);
      EXPECT_EQ(r.front(), 0u);
      EXPECT_EQ(r.back(), count);
      const std::size_t most = std::max<std::size_t>(1, count / (8 * jobs));
      for (std::size_t k = 0; k + 1 < r.size(); ++k) {
        EXPECT_GT(r[k + 1], r[k]) << count << " on " << jobs;
        EXPECT_LE(r[k + 1] - r[k], most) << count << " on " << jobs;
      }
      EXPECT_LE(r[r.size() - 1] - r[r.size() - 2], r[1] - r[0]) << count << " on " << jobs;
    }
}

TEST(CpuBaker, PerViewerSetsSumToOneBakeOfAllEvents) {
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(1, 1), "plane", Vec3d(0, 0, -1));
  scene::AddNode(&b.scene, scene::UvSphere(0.2), "ball", Vec3d(0.6, 0, -1.5));
  b.Finish({"plane", "ball"});
  auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, BakeOptions{});
  std::vector<ViewingEvent> viewer[3], all;
  for (int v = 0; v < 3; ++v)
    for (int i = 0; i < 20; ++i) {
      const Vec3d p = i % 2 ? Vec3d(0.02 * i - 0.2, 0.01 * v, -1) : Vec3d(0.6, 0, -1.3);
      viewer[v].push_back(Look(p, 0.1 + 0.01 * i));
      all.push_back(viewer[v].back());
    }
  AttentionSet sum, one;
  for (auto& ev : viewer) {
    AttentionSet s;
    baker->Bake(ev, &s);
    sum += s;
  }
  baker->Bake(all, &one);
  for (std::size_t t = 0; t < 2; ++t) {
    EXPECT_GT(one.textures[t].Sum(), 0.0);
    EXPECT_NEAR(sum.textures[t].Sum(), one.textures[t].Sum(), 1e-12 * one.textures[t].Sum());
    for (int j = 0; j < 512; j += 7)
      for (int i = 0; i < 512; i += 7)
        ASSERT_NEAR(sum.textures[t].At(i, j), one.textures[t].At(i, j),
                    1e-12 * (1 + one.textures[t].At(i, j)));
  }
}

TEST(CpuBaker, AnOutwardSphereIsPaintedOnTheSideFacingTheViewer) {
  Bench b;
  scene::AddNode(&b.scene, scene::UvSphere(0.2), "ball", Vec3d(0, 0, -1.5));
  b.Finish({"ball"});
  auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, BakeOptions{});
  AttentionSet s;
  baker->Bake({Look(Vec3d(0, 0, -1.3))}, &s);
  // The front pole faces +Z: u = azimuth/360° with the +Z direction at 90°, v = 0.5 at the equator.
  const AttentionTexture& t = s.textures[0];
  EXPECT_GT(t.At(128, 256), 0.15);
  EXPECT_EQ(t.At(384, 256), 0.0);  // the far side
  // The same sphere turned inward (a 360° surface) is seen from its back: nothing.
  Bench in;
  scene::AddNode(&in.scene, scene::UvSphere(0.2, 96, 48, true), "ball", Vec3d(0, 0, -1.5));
  in.Finish({"ball"});
  auto inward = CpuBaker::Create(in.scene, in.targets, &*in.caster, nullptr, BakeOptions{});
  AttentionSet none;
  EXPECT_EQ(inward->Bake({Look(Vec3d(0, 0, -1.3))}, &none).texel_updates, 0u);
}

TEST(AutoResolution, TexelsOfHalfTheNearestSigma) {
  // θ = 1° at 0.5 m: σ = 8.73 mm, texels of 4.36 mm. A 1 m² plane filling its UV square needs
  // 229 texels a side → 256; 4 m² → 458 → 512; 100 m² → 2,291, capped at 2,048. A plane using a
  // quarter of its UV square needs twice the resolution.
  BakeOptions o;
  o.resolution = 0;
  EXPECT_EQ(AutoResolution(scene::Rectangle(1, 1), o), 256);
  EXPECT_EQ(AutoResolution(scene::Rectangle(2, 2), o), 512);
  EXPECT_EQ(AutoResolution(scene::Rectangle(10, 10), o), 2048);
  scene::Mesh quarter = scene::Rectangle(1, 1);
  for (Vec2f& uv : quarter.uv[0]) uv *= 0.5f;
  EXPECT_EQ(AutoResolution(quarter, o), 512);
  o.near_m = 2.0;  // looked at from 2 m at the nearest: four times coarser
  EXPECT_EQ(AutoResolution(scene::Rectangle(1, 1), o), 64);
  // The baker gives each target its own.
  Bench b;
  scene::AddNode(&b.scene, scene::Rectangle(1, 1), "small", Vec3d(0, 0, -1));
  scene::AddNode(&b.scene, scene::Rectangle(2, 2), "large", Vec3d(0, 0, -3));
  b.Finish({"small", "large"});
  BakeOptions automatic;
  automatic.resolution = 0;
  auto baker = CpuBaker::Create(b.scene, b.targets, &*b.caster, nullptr, automatic);
  ASSERT_TRUE(baker.ok()) << baker.status().message();
  AttentionSet set;
  baker->Bake({Look(Vec3d(0, 0, -1))}, &set);
  EXPECT_EQ(set.textures[0].resolution(), 256);
  EXPECT_EQ(set.textures[1].resolution(), 512);
}

TEST(AttentionTexture, TenMillionEventsOnOneTexelSumExactly) {
  AttentionTexture t(512);
  float as_float = 0;
  for (int i = 0; i < 10000000; ++i) {
    t.Add(100, 200, 0.016667);
    as_float += 0.016667f;
  }
  const double want = 10000000 * 0.016667;
  EXPECT_NEAR(t.At(100, 200), want, 1e-6 * want);
  EXPECT_GT(std::abs(as_float - want), 1e-3 * want);  // what a float32 accumulator would have lost
  EXPECT_EQ(t.blocks_allocated(), 1u);                // storage only where attention landed
  // The block, its tile's table of 16, and the texture's table of 16 × 16 tiles.
  EXPECT_EQ(t.bytes(), 8u * 8u * sizeof(double) + 16u * sizeof(double*) + 16u * 16u * sizeof(void*));
}

TEST(AttentionTexture, AHugeTextureTouchedOnceHoldsItsTileTableAndOneBlock) {
  // 16384² (the largest resolution a bake takes): 512 × 512 tiles of one pointer each, one tile's
  // table of 16 blocks, one block; a flat table of its 4 million blocks would hold 32 MB.
  AttentionTexture t(16384);
  EXPECT_EQ(t.bytes(), 0u);
  t.Add(16383, 9000, 1.0);
  EXPECT_EQ(t.blocks_allocated(), 1u);
  EXPECT_EQ(t.bytes(), 512u * 512u * sizeof(void*) + 16u * sizeof(double*) + 64u * sizeof(double));
  EXPECT_EQ(t.At(16383, 9000), 1.0);
  EXPECT_EQ(t.At(16382, 9000), 0.0);
  EXPECT_EQ(t.Sum(), 1.0);
}

TEST(AttentionTexture, BlocksFreedAndTakenAgainStartAtZero) {
  // Blocks come from a shared pool: a texture's freed blocks are handed to the next one, and must
  // hold nothing of the old values (32,768 blocks, so whole chunks are freed and reused too).
  for (int round = 0; round < 3; ++round) {
    std::vector<AttentionTexture> many;
    for (int k = 0; k < 8; ++k) {
      many.emplace_back(1024);
      for (int y = 0; y < 1024; y += 16)
        for (int x = 0; x < 1024; x += 16) {
          EXPECT_EQ(many.back().At(x, y), 0.0) << round << " " << k << " " << x << " " << y;
          many.back().Add(x, y, 1.0 + round);
          many.back().Add(x + 1, y + 1, 2.0);
        }
      ASSERT_EQ(many.back().blocks_allocated(), 64u * 64u);
    }
    double sum = 0;
    for (const AttentionTexture& t : many) sum += t.Sum();
    EXPECT_DOUBLE_EQ(sum, 8.0 * 64 * 64 * (3.0 + round));
  }
}

TEST(AttentionTexture, FreedChunksAreKeptForTheNextTexturesUntilReleased) {
  // A 4096² texture touched on every block takes 262,144 blocks, 65 chunks of 4,095; freed, the pool
  // keeps those chunks, and the next such texture takes them again instead of new ones.
  AttentionTexture::ReleaseFreeBlocks();
  ASSERT_EQ(AttentionTexture::FreeBlockBytes(), 0u);
  const std::size_t chunk = 2u << 20, chunks = (512 * 512 + 4094) / 4095;
  auto touch_all = [] {
    AttentionTexture t(4096);
    for (int y = 0; y < 4096; y += 8)
      for (int x = 0; x < 4096; x += 8) t.Add(x + 3, y + 5, 1.0);
    return t;
  };
  { AttentionTexture t = touch_all(); }
  // Chunks other tests left partly in use may hold some of the blocks: at least 64 came back empty.
  const std::size_t kept = AttentionTexture::FreeBlockBytes();
  EXPECT_GE(kept, (chunks - 1) * chunk);
  EXPECT_LE(kept, (chunks + 1) * chunk);
  {
    AttentionTexture t = touch_all();
    EXPECT_LE(AttentionTexture::FreeBlockBytes(), kept - (chunks - 2) * chunk);  // taken again
    EXPECT_DOUBLE_EQ(t.Sum(), 512.0 * 512.0);
    EXPECT_EQ(t.At(3, 5), 1.0);
    EXPECT_EQ(t.At(4, 5), 0.0);
  }
  EXPECT_EQ(AttentionTexture::FreeBlockBytes(), kept);
  EXPECT_EQ(AttentionTexture::ReleaseFreeBlocks(), kept);
  EXPECT_EQ(AttentionTexture::FreeBlockBytes(), 0u);
  // Released while textures are in use: theirs stay.
  AttentionTexture held = touch_all();
  AttentionTexture::ReleaseFreeBlocks();
  EXPECT_DOUBLE_EQ(held.Sum(), 512.0 * 512.0);
}

TEST(AttentionSet, SummingByMoveEqualsSummingByCopy) {
  // A set of two textures; b overlaps a on one block and has one of its own.
  AttentionSet a, b;
  for (AttentionSet* s : {&a, &b}) {
    s->names = {"x", "y"};
    s->textures.emplace_back(64), s->textures.emplace_back(64);
  }
  a.textures[0].Add(1, 1, 1.0);
  b.textures[0].Add(1, 1, 0.5);
  b.textures[0].Add(40, 40, 2.0);
  b.textures[1].Add(3, 60, 4.0);
  AttentionSet by_copy = a, by_move = a;
  by_copy += b;
  by_move += std::move(b);
  for (std::size_t i = 0; i < 2; ++i)
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) EXPECT_EQ(by_move.textures[i].At(x, y), by_copy.textures[i].At(x, y));
  EXPECT_EQ(by_move.textures[0].At(1, 1), 1.5);
  EXPECT_EQ(by_move.textures[0].At(40, 40), 2.0);
  EXPECT_EQ(by_move.textures[1].At(3, 60), 4.0);
  // A set added to itself by move doubles (and keeps its blocks).
  by_move += std::move(by_move);
  EXPECT_EQ(by_move.textures[0].At(1, 1), 3.0);
  EXPECT_EQ(by_move.textures[1].At(3, 60), 8.0);
}

}  // namespace
}  // namespace regard::heatmap

namespace regard::heatmap {
namespace {

// One text of a bake's settings for provenance and cache keys: every option that shapes a texel
// changes it, threads and the memory limit do not.
TEST(SettingsText, EveryOptionThatShapesTheTexturesIsInIt) {
  const BakeOptions base;
  const std::string text = SettingsText(base, Backend::kCpu);
  std::vector<std::function<void(BakeOptions*)>> shaping = {
      [](BakeOptions* o) { o->model.kernel = Kernel::kCone; },
      [](BakeOptions* o) { o->model.theta_deg = 1.0000001; },
      [](BakeOptions* o) { o->model.cutoff_sigmas = 2; },
      [](BakeOptions* o) { o->model.along_depth = true; },
      [](BakeOptions* o) { o->visibility = Visibility::kShadowMap; },
      [](BakeOptions* o) { o->shadow_map_resolution = 128; },
      [](BakeOptions* o) { o->shadow_map_stride = 2; },
      [](BakeOptions* o) { o->resolution = 256; },
      [](BakeOptions* o) { o->near_m = 0.7; },
      [](BakeOptions* o) { o->max_resolution = 1024; },
      [](BakeOptions* o) { o->uv_set = 1; },
      [](BakeOptions* o) { o->whole_uv_space = true; }};
  for (std::size_t k = 0; k < shaping.size(); ++k) {
    BakeOptions o = base;
    shaping[k](&o);
    EXPECT_NE(SettingsText(o, Backend::kCpu), text) << k;
  }
  EXPECT_NE(SettingsText(base, Backend::kGl), text);
  BakeOptions threads = base;
  threads.jobs = 7;
  threads.max_memory_bytes = 1'000'000;
  EXPECT_EQ(SettingsText(threads, Backend::kCpu), text);
}

}  // namespace
}  // namespace regard::heatmap
