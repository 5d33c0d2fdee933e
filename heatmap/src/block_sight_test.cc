#include "block_sight.h"

#include <gtest/gtest.h>

#include <optional>

#include "regard/scene/synth.h"
#include "regard/scene/targets.h"
#include "regard/testing/support.h"

namespace regard::heatmap::internal {
namespace {

// A shelf of 40 products at 256² behind a fence of bars, 200 simulated looks, and every block
// within the cut of each look, with what SeenTexels says of it and what SeenTexel says texel by
// texel.
struct Counts {
  std::size_t blocks = 0, whole = 0;
  std::size_t per_texel = 0;         // texels SeenTexel accepts
  std::size_t missed = 0;            // of those, texels SeenTexels does not return
  std::size_t extra = 0;             // texels SeenTexels returns that SeenTexel does not accept
  std::size_t whole_not_facing = 0;  // texels of whole blocks that face no eye
};

class BlockSight : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene::SupermarketOptions so;
    so.bays = 2;
    so.products = 40;
    so.triangles = 60'000;
    so.occluder = scene::Occluder::kFence;
    scene::LookOptions lo;
    lo.count = 200;
    auto made = scene::MakeShelf(so, lo, (testing::TempDir() / "block_sight_shelf.glb").string());
    ASSERT_TRUE(made.ok()) << made.status().message();
    shelf_.emplace(std::move(*made));
    for (const scene::Target& t : shelf_->targets.targets)
      surfaces_.push_back(BuildTexelSurface(shelf_->scene.meshes[static_cast<std::size_t>(t.mesh)], 256));
  }

  static Counts Compare(Visibility vis) {
    BakeOptions o;
    o.visibility = vis;
    const scene::SceneState state = scene::RestState(shelf_->scene);
    DepthMap maps[2];
    Counts c;
    BakeStats stats;
    for (const ViewingEvent& e : shelf_->looks) {
      EventKernel ek;
      if (!Bakeable(e) || !KernelOf(e, o.model, &ek)) continue;
      EventSight sight{vis, false, maps};
      sight.Prepare(&*shelf_->caster, ek, o, &stats);
      for (std::size_t t = 0; t < shelf_->targets.targets.size(); ++t) {
        const TexelSurface& surf = surfaces_[t];
        for (int node : shelf_->targets.targets[t].nodes) {
          const NodeEvent v =
              InNodeFrame(ek, state.world_from_node[static_cast<std::size_t>(node)], sight, &*shelf_->caster);
          const Gaussian g = GaussianOf(v, o.model);
          for (const TexelSurface::Block& b : surf.blocks) {
            float w[kBlockTexels];
            const std::uint64_t inside =
                GaussianWeights(&surf.px[b.first], &surf.py[b.first], &surf.pz[b.first], g, w);
            if (!inside) continue;
            Facing facing[2] = {Facing::kMixed, Facing::kMixed};
            bool all_back = true;
            for (int j = 0; j < v.n_eyes; ++j)
              all_back = (facing[j] = FacingOf(b, v.eyes[j], v.flip)) == Facing::kAwayAll && all_back;
            if (all_back) continue;
            bool whole = false;
            const std::uint64_t seen =
                SeenTexels(v, surf, b, facing, inside, true, BestIsa(), &whole, &stats);
            std::uint64_t one_by_one = 0;
            for (std::uint64_t left = inside; left; left &= left - 1)
              if (SeenTexel(v, surf, b.first + static_cast<std::size_t>(__builtin_ctzll(left)), &stats))
                one_by_one |= left & -left;
            ++c.blocks;
            c.whole += whole;
            c.per_texel += static_cast<std::size_t>(Popcount(one_by_one));
            c.missed += static_cast<std::size_t>(Popcount(one_by_one & ~seen));
            c.extra += static_cast<std::size_t>(Popcount(seen & ~one_by_one));
            if (whole) {
              EXPECT_EQ(seen, inside);
              for (std::uint64_t left = inside; left; left &= left - 1) {
                const std::size_t i = b.first + static_cast<std::size_t>(__builtin_ctzll(left));
                bool faces = false;
                for (int j = 0; j < v.n_eyes; ++j)
                  faces = faces || FacingEye(v.em[j].s, surf.px[i], surf.py[i], surf.pz[i], surf.nx[i],
                                             surf.ny[i], surf.nz[i]) > 0;
                c.whole_not_facing += !faces;
              }
            }
          }
        }
      }
      sight.Finish(ek, &stats);
    }
    std::printf("%s: %zu blocks, %zu whole; %zu texels seen one by one, %zu missed, %zu extra\n",
                ToString(vis), c.blocks, c.whole, c.per_texel, c.missed, c.extra);
    return c;
  }

  static std::optional<scene::Shelf> shelf_;  // made once for the suite
  static std::vector<TexelSurface> surfaces_;
};
std::optional<scene::Shelf> BlockSight::shelf_;
std::vector<TexelSurface> BlockSight::surfaces_;

TEST_F(BlockSight, WithoutShadowMapsTheBlockStepIsTheTexelTestExactly) {
  // Exact rays and no occlusion test: SeenTexels returns what SeenTexel accepts texel by texel,
  // on every block within the cut (blocks facing an eye all over are settled whole without it).
  for (Visibility vis : {Visibility::kExact, Visibility::kNone}) {
    const Counts c = Compare(vis);
    ASSERT_GT(c.blocks, 10'000u) << ToString(vis);
    ASSERT_GT(c.per_texel, 100'000u) << ToString(vis);
    EXPECT_EQ(c.missed, 0u) << ToString(vis);
    EXPECT_EQ(c.extra, 0u) << ToString(vis);
    EXPECT_EQ(c.whole_not_facing, 0u) << ToString(vis);
    if (vis == Visibility::kNone) {
      EXPECT_GT(c.whole, c.blocks / 2);  // most are settled whole
    } else {
      EXPECT_EQ(c.whole, 0u);  // exact rays settle no block whole
    }
  }
}

TEST_F(BlockSight, WithShadowMapsWholeBlocksFaceAnEyeAndDifferFromTheTexelTestByAHair) {
  // With the depth maps, blocks the whole-block test passes are seen whole: every texel faces an
  // eye, and the texels the per-texel test would have called hidden (their depth within the
  // block's slack behind the map) are few. Texels the per-texel test sees are never lost, but
  // for the vector builds' rounding against SeenTexel's scalar arithmetic at the bias's edge.
  const Counts c = Compare(Visibility::kShadowMap);
  ASSERT_GT(c.blocks, 10'000u);
  EXPECT_GT(c.whole, c.blocks / 2);
  EXPECT_EQ(c.whole_not_facing, 0u);
  EXPECT_LT(static_cast<double>(c.extra), 0.005 * static_cast<double>(c.per_texel))
      << c.extra << " of " << c.per_texel;
  EXPECT_LT(static_cast<double>(c.missed), 1e-4 * static_cast<double>(c.per_texel))
      << c.missed << " of " << c.per_texel;
}

}  // namespace
}  // namespace regard::heatmap::internal
