#include "regard/scene/synth.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>

#include "document.h"
#include "regard/scene/targets.h"
#include "regard/testing/support.h"

namespace regard::scene {
namespace {

std::string Bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

TEST(Supermarket, ProductsStandOnTheBoardsWithTheirOwnUvs) {
  SupermarketOptions o;
  o.products = 60;
  o.bays = 2;
  o.shelves = 5;
  const std::string path = (testing::TempDir() / "shelf.glb").string();
  auto info = WriteSupermarket(o, path);
  ASSERT_TRUE(info.ok()) << info.status().ToString();
  EXPECT_EQ(info->products, 60);
  auto s = LoadScene(path);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->triangle_count(), info->triangles);
  TargetOptions to;
  to.patterns = {"product_*"};
  auto targets = SelectTargets(*s, to);
  ASSERT_TRUE(targets.ok());
  EXPECT_EQ(targets->targets.size(), 60u);
  const SceneState rest = RestState(*s);
  std::set<int> meshes;
  for (const Target& t : targets->targets) {
    meshes.insert(t.mesh);
    // Inside the shelf: 0 ≤ x ≤ 2 m, on or above the base, behind the front (z ≤ 0).
    const Vec3d at(rest.world_from_node[static_cast<std::size_t>(t.nodes[0])][3]);
    EXPECT_GE(at.x, 0.0);
    EXPECT_LE(at.x, 2.0);
    EXPECT_GE(at.y, 0.12);
    EXPECT_LT(at.z, 0.0);
  }
  // Five kinds in three brands at most, each product mesh with a clean UV layout and a label.
  EXPECT_LE(meshes.size(), 15u);
  for (int m : meshes) {
    const UvReport r = CheckUvs(s->meshes[static_cast<std::size_t>(m)], UvCheckOptions{});
    EXPECT_EQ(r.overlap_share, 0.0) << s->meshes[static_cast<std::size_t>(m)].name;
    EXPECT_EQ(r.outside_share, 0.0) << s->meshes[static_cast<std::size_t>(m)].name;
    const int mat = s->meshes[static_cast<std::size_t>(m)].primitives[0].material;
    ASSERT_GE(mat, 0);
    EXPECT_GE(s->materials[static_cast<std::size_t>(mat)].base_color_texture, 0);
  }
}

TEST(Supermarket, TheSameSeedWritesTheSameFileAndTheBudgetIsMet) {
  SupermarketOptions o;
  o.triangles = 200'000;
  const std::string a = (testing::TempDir() / "a.glb").string(), b = (testing::TempDir() / "b.glb").string(),
                    c = (testing::TempDir() / "c.glb").string();
  auto ia = WriteSupermarket(o, a);
  ASSERT_TRUE(ia.ok());
  ASSERT_TRUE(WriteSupermarket(o, b).ok());
  o.seed = 2;
  ASSERT_TRUE(WriteSupermarket(o, c).ok());
  EXPECT_EQ(Bytes(a), Bytes(b));
  EXPECT_NE(Bytes(a), Bytes(c));
  // The products take the budget, to the nearest subdivision step (here about 13%).
  EXPECT_GT(ia->triangles, 175'000u);
  EXPECT_LT(ia->triangles, 225'000u);
  EXPECT_GT(ia->detail, 1);
}

TEST(Supermarket, RaysPassTheGlassPaneAndStopAtTheFence) {
  for (Occluder occ : {Occluder::kGlass, Occluder::kFence}) {
    SupermarketOptions o;
    o.bays = 1;
    o.products = 20;
    o.occluder = occ;
    const std::string path = (testing::TempDir() / (std::string("occ_") + ToString(occ) + ".glb")).string();
    ASSERT_TRUE(WriteSupermarket(o, path).ok());
    auto s = LoadScene(path);
    ASSERT_TRUE(s.ok());
    auto caster = RayCaster::Create(*s);
    ASSERT_TRUE(caster.ok());
    // A fence bar stands at x = 0.05 (bars every 10 cm from 5 cm); look straight at it from 1 m.
    const Hit h = caster->Cast(Ray{{0.05, 1.0, 1.0}, {0, 0, -1}});
    ASSERT_TRUE(h.hit());
    const std::string name = s->nodes[static_cast<std::size_t>(h.node)].name;
    if (occ == Occluder::kFence) {
      EXPECT_EQ(name.rfind("fence_v", 0), 0u) << name;
      EXPECT_NEAR(h.distance, 1.0 - 0.25 - 0.01, 1e-4);
    } else {
      EXPECT_NE(name, "glass_pane");
      EXPECT_GT(h.distance, 1.0);
    }
  }
}

TEST(Supermarket, BadOptionsAreRefusedByName) {
  SupermarketOptions o;
  o.products = 10'000;
  auto r = WriteSupermarket(o, (testing::TempDir() / "x.glb").string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("products"), std::string::npos);
  o = SupermarketOptions{};
  r = WriteSupermarket(o, (testing::TempDir() / "x.obj").string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(".glb"), std::string::npos);
}

TEST(VideoSphere, ASphereAroundTheViewerWithEquirectangularUvs) {
  const auto dir = regard::testing::TempDir();
  VideoSphereOptions o;
  o.radius_m = 10;
  o.centre = Vec3d(1, 1.5, -2);
  auto tris = WriteVideoSphere(o, (dir / "sphere.glb").string());
  ASSERT_TRUE(tris.ok()) << tris.status().ToString();
  EXPECT_EQ(*tris,
            2u * 96 * 48 - 2 * 96);  // two triangles per quad, one at the poles (the other has no area)
  auto s = LoadScene((dir / "sphere.glb").string());
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->nodes.size(), 1u);
  EXPECT_EQ(s->nodes[0].name, "video");
  ASSERT_TRUE(s->meshes[0].HasUv(0));
  EXPECT_EQ(s->materials.size(), 1u);
  auto rc = RayCaster::Create(*s);
  ASSERT_TRUE(rc.ok());
  // From the centre, straight ahead (−Z): 10 m away less the facets' sag, at u = 3/4 (azimuth 270°
  // from +X toward +Z), v = 1/2 (the equator), on the sphere's front side.
  const Hit h = rc->Cast(Ray{o.centre, Vec3d(0, 0, -1)});
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.distance, 10.0, 10.0 * (1 - std::cos(kPi / 96) * std::cos(kPi / 96)) + 1e-6);
  EXPECT_NEAR(h.uv.x, 0.75, 0.01);
  EXPECT_NEAR(h.uv.y, 0.5, 0.01);
  o.radius_m = 0;
  EXPECT_EQ(WriteVideoSphere(o, (dir / "bad.glb").string()).status().message(),
            "video sphere: radius_m: must be in (0.1, 1000)");
  o.radius_m = 5;
  EXPECT_EQ(WriteVideoSphere(o, (dir / "no" / "such" / "dir.glb").string()).status().code(),
            StatusCode::kIoError);
}

TEST(DecodeTexture, TheSpheresGridDecodesToItsPixels) {
  const std::string path = (testing::TempDir() / "grid_sphere.glb").string();
  ASSERT_TRUE(WriteVideoSphere(VideoSphereOptions{}, path).ok());
  auto s = LoadScene(path);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  ASSERT_EQ(s->materials.size(), 1u);
  const int tex = s->materials[0].base_color_texture;
  ASSERT_GE(tex, 0);
  auto im = DecodeTexture(*s, tex);
  ASSERT_TRUE(im.ok()) << im.status().ToString();
  ASSERT_EQ(im->width, 512);
  ASSERT_EQ(im->height, 256);
  ASSERT_EQ(im->rgba.size(), 512u * 256u * 4u);
  auto px = [&](int x, int y, int c) {
    return int{im->rgba[4 * (static_cast<std::size_t>(y) * 512 + x) + c]};
  };
  // 15° into a 30° cell: the light background; the 0° meridian (x = 0) and the equator (row 128)
  // the dark major lines; opaque everywhere.
  const int x15 = 512 * 15 / 360, y15 = 256 * 15 / 180;
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(px(x15, y15, c), 205);
    EXPECT_EQ(px(0, y15, c), 60);
    EXPECT_EQ(px(x15, 128, c), 60);
  }
  EXPECT_EQ(px(x15, y15, 3), 255);
  // A texture the file does not have, and image bytes that are not an image.
  auto missing = DecodeTexture(*s, 7);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("texture 7 does not exist (the file has 1)"), std::string::npos)
      << missing.status().ToString();
  Scene broken = *s;
  auto doc = std::make_shared<Document>(*s->document);
  doc->model.images[0].image.assign(100, 7);
  broken.document = doc;
  auto bad = DecodeTexture(broken, tex);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("image 0 (latitude-longitude grid): does not decode"),
            std::string::npos)
      << bad.status().ToString();
}

TEST(SimulateLooks, LooksLandOnTheShelfFromInFrontWithConvergingEyes) {
  SupermarketOptions o;
  o.bays = 2;
  o.products = 40;
  const std::string path = (testing::TempDir() / "looks.glb").string();
  ASSERT_TRUE(WriteSupermarket(o, path).ok());
  auto s = LoadScene(path);
  ASSERT_TRUE(s.ok());
  auto caster = RayCaster::Create(*s);
  ASSERT_TRUE(caster.ok());
  TargetOptions to;
  to.patterns = {"product_*"};
  auto targets = SelectTargets(*s, to);
  ASSERT_TRUE(targets.ok());
  std::vector<int> nodes;
  for (const Target& t : targets->targets) nodes.push_back(t.nodes[0]);
  LookOptions lo;
  lo.count = 500;
  const std::vector<ViewingEvent> looks = SimulateLooks(*s, *caster, nodes, lo);
  ASSERT_GT(looks.size(), 480u);
  std::size_t on_products = 0;
  for (std::size_t i = 0; i < looks.size(); ++i) {
    const ViewingEvent& e = looks[i];
    ASSERT_TRUE(e.point_of_regard && e.world_from_head);
    on_products += e.object.rfind("product_", 0) == 0;
    const Vec3d head = e.world_from_head->translation;
    EXPECT_GE(head.z, 0.8);
    EXPECT_LE(head.z, 1.6);
    // The head faces the point: it lies on the head's −z axis.
    const Vec3d in_head = e.world_from_head->Inverse() * *e.point_of_regard;
    EXPECT_NEAR(in_head.x, 0.0, 1e-9);
    EXPECT_NEAR(in_head.y, 0.0, 1e-9);
    EXPECT_LT(in_head.z, -0.5);
    if (i > 0) {
      EXPECT_GT(e.start, looks[i - 1].start + looks[i - 1].duration);
    }
  }
  // Most looks reach the product aimed at or a neighbour; a few end on a board's edge.
  EXPECT_GT(on_products, looks.size() * 8 / 10);
}

}  // namespace
}  // namespace regard::scene
