#include "regard/scene/targets.h"

#include <gtest/gtest.h>

#include "regard/testing/support.h"

namespace regard::scene {
namespace {

// Quads (two triangles split on the diagonal) of 1 m² each, side by side in x, with the given UV
// rectangles (u0, v0, u1, v1).
Mesh Quads(const std::vector<glm::dvec4>& uv_rects) {
  Mesh m;
  for (std::size_t q = 0; q < uv_rects.size(); ++q) {
    const auto base = static_cast<std::uint32_t>(m.positions.size());
    const float x = 2.0f * static_cast<float>(q);
    m.positions.insert(m.positions.end(), {{x, 0, 0}, {x + 1, 0, 0}, {x + 1, 1, 0}, {x, 1, 0}});
    const glm::dvec4& r = uv_rects[q];
    m.uv[0].insert(m.uv[0].end(), {Vec2f(Vec2d(r.x, r.y)), Vec2f(Vec2d(r.z, r.y)), Vec2f(Vec2d(r.z, r.w)),
                                   Vec2f(Vec2d(r.x, r.w))});
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  m.primitives.push_back(Primitive{0, static_cast<std::uint32_t>(m.triangle_count()), -1, {true, false}});
  return m;
}

TEST(CheckUvs, ClosedFormLayouts) {
  UvCheckOptions o;
  // One quad filling [0,1]²: no overlap (the diagonal is covered once), nothing outside.
  UvReport one = CheckUvs(Quads({{0, 0, 1, 1}}), o);
  EXPECT_DOUBLE_EQ(one.surface_m2, 1.0);
  EXPECT_DOUBLE_EQ(one.overlap_share, 0.0);
  EXPECT_DOUBLE_EQ(one.outside_share, 0.0);
  EXPECT_FALSE(one.warn);
  // Two quads on the same UVs (a mirrored or copied face): all of the surface overlaps.
  EXPECT_DOUBLE_EQ(CheckUvs(Quads({{0, 0, 1, 1}, {0, 0, 1, 1}}), o).overlap_share, 1.0);
  // Two quads [0, 0.5] and [0.25, 0.75] in u: half of each overlaps.
  UvReport half = CheckUvs(Quads({{0, 0, 0.5, 1}, {0.25, 0, 0.75, 1}}), o);
  EXPECT_NEAR(half.overlap_share, 0.5, 1e-9);
  EXPECT_TRUE(half.warn);
  // A quad at [0.5, 1.5] in u: half of it lies outside [0, 1]².
  UvReport out = CheckUvs(Quads({{0.5, 0, 1.5, 1}}), o);
  EXPECT_NEAR(out.outside_share, 0.5, 1e-12);
  EXPECT_TRUE(out.warn);
  // A triangle with zero UV area.
  EXPECT_EQ(CheckUvs(Quads({{0.2, 0.2, 0.2, 0.2}}), o).degenerate, 2u);
}

TEST(CheckUvs, ImageShowsOverlapInRed) {
  UvCheckOptions o;
  o.resolution = 64;
  std::vector<std::uint8_t> rgb;
  CheckUvs(Quads({{0, 0, 0.5, 1}, {0.25, 0, 0.75, 1}}), o, &rgb);
  ASSERT_EQ(rgb.size(), 64u * 64u * 3u);
  auto at = [&](int x, int y) { return &rgb[(static_cast<std::size_t>(y) * 64 + x) * 3]; };
  EXPECT_EQ(at(5, 30)[0], 150);   // u < 0.25: one quad, grey
  EXPECT_EQ(at(20, 30)[0], 230);  // 0.25 < u < 0.5: both, red
  EXPECT_EQ(at(20, 30)[1], 20);
  EXPECT_EQ(at(60, 30)[0], 0);  // u > 0.75: empty
  const auto png = testing::TempDir() / "uv.png";
  ASSERT_TRUE(WritePng(png.string(), 64, 64, rgb).ok());
  EXPECT_GT(std::filesystem::file_size(png), 60u);
  EXPECT_FALSE(WritePng("/nonexistent/dir/uv.png", 64, 64, rgb).ok());
}

TEST(SelectTargets, PatternsUvsAndSharedInstances) {
  Scene s;
  s.source_file = "shop.glb";
  s.meshes.push_back(Quads({{0, 0, 1, 1}}));
  s.meshes.back().name = "sign";
  Mesh bare = Quads({{0, 0, 1, 1}});
  bare.uv[0].clear();
  bare.primitives[0].has_uv[0] = false;
  bare.name = "wall";
  s.meshes.push_back(bare);
  for (const char* name : {"Sign.001", "Sign.002", "Sign.003", "Wall"}) {
    Node n;
    n.name = name;
    n.mesh = std::string(name) == "Wall" ? 1 : 0;
    s.roots.push_back(static_cast<int>(s.nodes.size()));
    s.nodes.push_back(n);
  }
  // Default: every node with UVs; the wall is left out with a warning.
  auto all = SelectTargets(s, {});
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->targets.size(), 3u);
  ASSERT_EQ(all->warnings.size(), 1u);
  EXPECT_NE(all->warnings[0].find("1 node(s) have no TEXCOORD_0"), std::string::npos) << all->warnings[0];
  EXPECT_NE(all->warnings[0].find("'Wall'"), std::string::npos);
  EXPECT_EQ(all->target_of_node[3], -1);
  // Shared: the three signs aggregate into one texture.
  TargetOptions shared;
  shared.patterns = {"Sign.*"};
  shared.share_instances = true;
  auto one = SelectTargets(s, shared);
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one->targets.size(), 1u);
  EXPECT_EQ(one->targets[0].nodes, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(one->targets[0].name, "sign");
  // Explicitly asking for the wall, or for a name that does not exist, is an error.
  TargetOptions wall;
  wall.patterns = {"Wall"};
  auto w = SelectTargets(s, wall);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.status().message().find("no TEXCOORD_0"), std::string::npos) << w.status().message();
  TargetOptions typo;
  typo.patterns = {"Sing*"};
  auto t = SelectTargets(s, typo);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.status().message().find("'Sing*' matches no node"), std::string::npos) << t.status().message();
}

TEST(SelectTargets, RealFiles) {
  REGARD_DATA_OR_SKIP(box, "gltf-assimp-testmodels/glTF2/BoxTextured-glTF/BoxTextured.gltf");
  auto s = LoadScene(box.string());
  ASSERT_TRUE(s.ok());
  auto t = SelectTargets(*s, {});
  ASSERT_TRUE(t.ok());
  ASSERT_EQ(t->targets.size(), 1u);
  // Its UVs run from u = 0 to 6 (one logo tile a face, with a mirrored-repeat sampler): five of the
  // six faces lie outside [0, 1]².
  const UvReport r = CheckUvs(s->meshes[t->targets[0].mesh], UvCheckOptions{});
  EXPECT_NEAR(r.outside_share, 5.0 / 6.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.overlap_share, 0.0);
  EXPECT_DOUBLE_EQ(r.surface_m2, 6.0);
  EXPECT_TRUE(r.warn);
  REGARD_DATA_OR_SKIP(engine, "gltf-assimp-testmodels/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb");
  auto e = LoadScene(engine.string());
  ASSERT_TRUE(e.ok());
  auto none = SelectTargets(*e, {});
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->targets.empty());  // no mesh of the engine has UVs
  ASSERT_EQ(none->warnings.size(), 1u);
  EXPECT_EQ(none->warnings[0].rfind("67 node(s) have no TEXCOORD_0", 0), 0u) << none->warnings[0];
  TargetOptions every;
  every.patterns = {"*"};
  EXPECT_FALSE(SelectTargets(*e, every).ok());
}

}  // namespace
}  // namespace regard::scene
