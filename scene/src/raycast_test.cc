#include "regard/scene/raycast.h"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "regard/scene/shapes.h"
#include "regard/testing/support.h"

namespace regard::scene {
namespace {

Scene SpheresAt(const std::vector<std::pair<Vec3d, double>>& centres_and_radii) {
  Scene s;
  for (const auto& [c, r] : centres_and_radii) AddNode(&s, UvSphere(r), "sphere", c);
  return s;
}

Vec3d Jitter(const Vec3d& d, double sigma_deg, std::mt19937* rng) {
  std::normal_distribution<double> noise(0.0, DegToRad(sigma_deg));
  const Vec3d e1 = glm::normalize(glm::cross(d, Vec3d(0, 1, 0))), e2 = glm::cross(e1, d);
  return glm::normalize(d + std::tan(noise(*rng)) * e1 + std::tan(noise(*rng)) * e2);
}

TEST(RayCaster, HitsTheBoxTexturedFrontFaceWithItsUv) {
  REGARD_DATA_OR_SKIP(path, "gltf-assimp-testmodels/glTF2/BoxTextured-glTF/BoxTextured.gltf");
  auto s = LoadScene(path.string());
  ASSERT_TRUE(s.ok());
  auto rc = RayCaster::Create(*s);
  ASSERT_TRUE(rc.ok()) << rc.status().message();
  EXPECT_EQ(rc->triangle_count(), 12u);
  // Toward the cube's +Z face, expressed in the world through the node hierarchy.
  const SceneState st = RestState(*s);
  const int node = [&] {
    for (std::size_t i = 0; i < s->nodes.size(); ++i)
      if (s->nodes[i].mesh >= 0) return static_cast<int>(i);
    return -1;
  }();
  ASSERT_GE(node, 0);
  const Mat4d& w = st.world_from_node[node];
  const Vec3d face_centre = Vec3d(w * glm::dvec4(0, 0, 0.5, 1)), outside = Vec3d(w * glm::dvec4(0, 0, 3, 1));
  Hit h = rc->Cast(Ray{outside, glm::normalize(face_centre - outside)});
  ASSERT_TRUE(h.hit());
  EXPECT_EQ(h.node, node);
  EXPECT_NEAR(h.distance, glm::distance(face_centre, outside), 1e-5);
  EXPECT_NEAR(glm::distance(h.local_point, Vec3d(0, 0, 0.5)), 0, 1e-5);
  // The face's UV at its centre is the mean of its four corners' UVs (an affine quad mapping).
  const Mesh& m = s->meshes[s->nodes[node].mesh];
  std::set<std::uint32_t> face;  // the vertices of the triangles lying in z = 0.5
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const std::uint32_t* i = &m.indices[3 * t];
    if (m.positions[i[0]].z > 0.49f && m.positions[i[1]].z > 0.49f && m.positions[i[2]].z > 0.49f)
      face.insert({i[0], i[1], i[2]});
  }
  ASSERT_EQ(face.size(), 4u);
  Vec2d mean(0);
  for (std::uint32_t v : face) mean += Vec2d(m.uv[0][v]);
  mean /= 4.0;
  EXPECT_NEAR(h.uv.x, mean.x, 1e-5);
  EXPECT_NEAR(h.uv.y, mean.y, 1e-5);
  // Beyond max_distance: a miss.
  EXPECT_FALSE(rc->Cast(Ray{outside, glm::normalize(face_centre - outside)}, 1.0).hit());
}

TEST(RayCaster, APoseChangeMovesTheInstance) {
  Scene s = SpheresAt({{Vec3d(0, 0, -2), 0.1}});
  auto rc = RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  const Ray ahead{Vec3d(0.0), Vec3d(0, 0, -1)};
  EXPECT_NEAR(rc->Cast(ahead).distance, 1.9, 1e-4);
  Motion m;
  m.tracks.push_back(PoseTrack{0, {0}, {Rigid3d{Quatd(1, 0, 0, 0), Vec3d(1, 0, -2)}}});
  SceneState st;
  Evaluate(s, m, 0, &st);
  rc->Update(st);
  EXPECT_FALSE(rc->Cast(ahead).hit());
  Hit h = rc->Cast(Ray{Vec3d(0.0), glm::normalize(Vec3d(1, 0, -2))});
  ASSERT_TRUE(h.hit());
  EXPECT_NEAR(h.distance, std::sqrt(5.0) - 0.1, 1e-4);
  EXPECT_NEAR(glm::length(h.local_point), 0.1, 1e-4);  // on the sphere, in its own frame
}

TEST(RayCaster, ADepthMapIsTheDistanceOfEachRaysFirstHit) {
  // Two spheres, one in front of the other's edge; 37 × 37 rays over a 12° square (not a multiple of
  // the 16-ray packets), before and after one sphere moves (ray by ray then).
  Scene s = SpheresAt({{Vec3d(0, 0, -2), 0.1}, {Vec3d(0.08, 0.02, -1.5), 0.05}});
  auto rc = RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  std::vector<Vec3f> dirs;
  for (int j = 0; j < 37; ++j)
    for (int i = 0; i < 37; ++i) {
      const double x = std::tan(DegToRad(-6 + 12.0 * i / 36)), y = std::tan(DegToRad(-6 + 12.0 * j / 36));
      dirs.emplace_back(glm::normalize(Vec3d(x, y, -1)));
    }
  for (int moved = 0; moved < 2; ++moved) {
    if (moved) {
      Motion m;
      m.tracks.push_back(PoseTrack{1, {0}, {Rigid3d{Quatd(1, 0, 0, 0), Vec3d(-0.05, 0, -1.5)}}});
      SceneState st;
      Evaluate(s, m, 0, &st);
      rc->Update(st);
    }
    std::vector<float> depth(dirs.size());
    rc->Distances(Vec3d(0.0), dirs.data(), dirs.size(), 3.0, depth.data());
    int hits = 0, near_hits = 0;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const Hit h = rc->Cast(Ray{Vec3d(0.0), Vec3d(dirs[i])}, 3.0);
      EXPECT_NEAR(depth[i], h.hit() ? h.distance : 3.0, 1e-5) << i;
      hits += h.hit();
      near_hits += h.hit() && h.distance < 1.6;
    }
    EXPECT_GT(hits, 40);
    EXPECT_GT(near_hits, 10);
    // The same rays in calls of other sizes (single rays below 10, packets of 16 and what is left):
    // the same distances, to the round-off in which Embree's packet and single-ray code differ.
    for (std::size_t batch : {1, 5, 9, 10, 17}) {
      std::vector<float> again(dirs.size());
      for (std::size_t first = 0; first < dirs.size(); first += batch)
        rc->Distances(Vec3d(0.0), dirs.data() + first, std::min(batch, dirs.size() - first), 3.0,
                      again.data() + first);
      for (std::size_t i = 0; i < dirs.size(); ++i)
        ASSERT_NEAR(again[i], depth[i], 1e-5) << batch << " " << i;
    }
  }
}

TEST(RayCaster, ASmallSphereAtTwoMetresWithOneDegreeNoiseWithAndWithoutTolerance) {
  // A 5 cm sphere (angular radius 1.43°) at 2 m with 1° gaze noise per axis: a single ray hits it
  // with probability 1 - exp(-1.43² / 2) = 64 %; a 1° tolerance widens that to
  // 1 - exp(-2.43² / 2) = 95 %.
  Scene s = SpheresAt({{Vec3d(0, 0, -2), 0.05}});
  auto rc = RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  std::mt19937 rng(3);
  const int n = 20000;
  int hits = 0, cone_hits = 0;
  ConeOptions cone;  // 1°
  ASSERT_EQ(cone.Check(), "");
  const double r = std::atan(0.05 / 2.0) * 180 / kPi;
  for (int i = 0; i < n; ++i) {
    const Ray ray{Vec3d(0.0), Jitter(Vec3d(0, 0, -1), 1.0, &rng)};
    hits += rc->Cast(ray).hit();
    const Hit c = rc->CastCone(ray, cone, {});
    cone_hits += c.hit();
    if (c.hit()) {
      ASSERT_LE(c.angle_deg, 1.0 + 1e-9);
    }
  }
  const double expected = 1 - std::exp(-r * r / 2), expected_cone = 1 - std::exp(-(r + 1) * (r + 1) / 2);
  EXPECT_NEAR(hits / static_cast<double>(n), expected, 0.015);  // binomial σ = 0.34 %
  EXPECT_NEAR(cone_hits / static_cast<double>(n), expected_cone, 0.01);
  EXPECT_GE(cone_hits / static_cast<double>(n), 0.94);
}

TEST(RayCaster, ConePrefersTheSmallestAngleThenTheNearest) {
  // Ray along -Z misses both: sphere A 0.5° off at 4 m, sphere B 0.8° off at 1 m (both 1 cm).
  auto off = [](double deg, double dist, double side) {
    return Vec3d(side * dist * std::tan(DegToRad(deg)), 0, -dist);
  };
  const double ra = 4 * std::tan(DegToRad(0.3)), rb = 1 * std::tan(DegToRad(0.3));
  Scene s = SpheresAt({{off(0.8, 4, 1), ra}, {off(1.1, 1, -1), rb}});
  auto rc = RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  ConeOptions cone;
  const Ray ray{Vec3d(0.0), Vec3d(0, 0, -1)};
  ASSERT_FALSE(rc->Cast(ray).hit());
  Hit h = rc->CastCone(ray, cone, {});
  ASSERT_TRUE(h.hit());
  EXPECT_EQ(h.node, 0);                       // its edge is 0.5° away, B's 0.8°
  EXPECT_NEAR(h.angle_deg, 0.5, 0.1 + 1e-9);  // to the ring step
  // Only B accepted: A occludes nothing here, so B is found at its own angle.
  Hit b = rc->CastCone(ray, cone, {0, 1});
  ASSERT_TRUE(b.hit());
  EXPECT_EQ(b.node, 1);
  EXPECT_NEAR(b.angle_deg, 0.8, 0.1 + 1e-9);
  // Nothing accepted: no hit.
  EXPECT_FALSE(rc->CastCone(ray, cone, {0, 0}).hit());
}

TEST(RayCaster, AcceptedObjectsBehindAnOccluderStayHidden) {
  // A big non-target sphere right in front hides a target sphere behind it: the central ray hits
  // the occluder, and no ray of the 1° cone reaches the target.
  Scene s = SpheresAt({{Vec3d(0, 0, -1), 0.2}, {Vec3d(0, 0, -3), 0.05}});
  auto rc = RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  EXPECT_FALSE(rc->CastCone(Ray{Vec3d(0.0), Vec3d(0, 0, -1)}, ConeOptions{}, {0, 1}).hit());
}

TEST(RayCaster, MorphedGeometryIsRefitted) {
  Scene s;
  Mesh quad;  // a 2 m square facing +Z at z = 0, pushed to z = -1 by its morph target
  quad.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  quad.indices = {0, 1, 2, 0, 2, 3};
  quad.morph_deltas = {{{0, 0, -1}, {0, 0, -1}, {0, 0, -1}, {0, 0, -1}}};
  quad.morph_weights = {0.0f};
  quad.primitives.push_back(Primitive{0, 2, -1, {false, false}});
  s.meshes.push_back(quad);
  s.nodes.push_back(Node{});
  s.nodes[0].mesh = 0;
  s.roots = {0};
  auto rc = RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  const Ray ray{Vec3d(0, 0, 5), Vec3d(0, 0, -1)};
  EXPECT_NEAR(rc->Cast(ray).distance, 5.0, 1e-5);
  SceneState st = RestState(s);
  st.morph_weights[0] = {0.5f};
  rc->Update(st);
  EXPECT_NEAR(rc->Cast(ray).distance, 5.5, 1e-5);
  // Deformable geometry is world-space triangles: its front is found from them.
  EXPECT_FALSE(rc->Cast(ray).back_face);
  EXPECT_TRUE(rc->Cast({Vec3d(0, 0, -5), Vec3d(0, 0, 1)}).back_face);
}

TEST(RayCaster, BackFacesFollowTheWindingInTheWorld) {
  // A square facing +Z at z = -1: front from the viewer; turned half round, its back; mirrored (scale
  // x by -1: glTF turns the winding round), its back although its vertices face the viewer; and
  // after moving (the node leaves the top level), the same.
  Scene s;
  AddNode(&s, Rectangle(1, 1), "front", Vec3d(-2, 0, -1));
  const int turned = AddNode(&s, Rectangle(1, 1), "turned", Vec3d(0, 0, -1));
  s.nodes[static_cast<std::size_t>(turned)].rotation = glm::angleAxis(kPi, Vec3d(0, 1, 0));
  const int mirrored = AddNode(&s, Rectangle(1, 1), "mirrored", Vec3d(2, 0, -1));
  s.nodes[static_cast<std::size_t>(mirrored)].scale = Vec3d(-1, 1, 1);
  auto rc = RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  auto at = [&](double x) { return rc->Cast({Vec3d(x, 0, 0), Vec3d(0, 0, -1)}); };
  EXPECT_EQ(at(-2).node, 0);
  EXPECT_FALSE(at(-2).back_face);
  EXPECT_EQ(at(0).node, turned);
  EXPECT_TRUE(at(0).back_face);
  EXPECT_EQ(at(2).node, mirrored);
  EXPECT_TRUE(at(2).back_face);
  EXPECT_FALSE(rc->Cast({Vec3d(2, 0, -2), Vec3d(0, 0, 1)}).back_face);
  SceneState st = RestState(s);
  st.world_from_node[0][3] = glm::dvec4(-2, 0.1, -1, 1);  // moved up 10 cm
  rc->Update(st);
  EXPECT_FALSE(at(-2).back_face);
  EXPECT_TRUE(rc->Cast({Vec3d(-2, 0, -2), Vec3d(0, 0, 1)}).back_face);
}

}  // namespace
}  // namespace regard::scene
