#include "regard/tracking/marker_map.h"

#include <gtest/gtest.h>

#include "regard/scene/shapes.h"
#include "test_frames.h"

namespace regard::tracking {
namespace {

void ExpectNear(const Vec3d& a, const Vec3d& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(MarkerMap, CornersComeFromEachMarkerNodesSquareInTheWorld) {
  const scene::Scene s = test_frames::MarkerRoom(0.15);
  auto map = MarkerMapFromScene(s);
  ASSERT_TRUE(map.ok()) << map.status().message();
  ASSERT_EQ(map->markers.size(), 8u);
  // Marker 1: at (0, 1.3, −3.5) facing +Z: top-left is up and to the left seen from the front.
  const Marker* m = map->Find("apriltag36h11", 1);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->node, "marker_apriltag36h11_1");
  EXPECT_NEAR(m->side_m, 0.15, 1e-6);  // the mesh holds float32
  ExpectNear(m->corners[0], Vec3d(-0.075, 1.375, -3.5), 1e-6);
  ExpectNear(m->corners[1], Vec3d(0.075, 1.375, -3.5), 1e-6);
  ExpectNear(m->corners[2], Vec3d(0.075, 1.225, -3.5), 1e-6);
  ExpectNear(m->corners[3], Vec3d(-0.075, 1.225, -3.5), 1e-6);
  // Marker 6 on the left wall faces +X: seen from the front (from +X, looking toward −X), its left
  // is toward +Z.
  const Marker* side = map->Find("apriltag36h11", 6);
  ASSERT_NE(side, nullptr);
  ExpectNear(side->corners[0], Vec3d(-1.5, 1.675, -1.925), 1e-6);
  ExpectNear(side->corners[1], Vec3d(-1.5, 1.675, -2.075), 1e-6);
  EXPECT_EQ(map->Find("apriltag36h11", 9), nullptr);
  EXPECT_EQ(map->Find("aruco4x4_50", 1), nullptr);
}

TEST(MarkerMap, FamiliesWithAnUnderscoreAndScaledNodesReadRight) {
  scene::Scene s;
  const int n = scene::AddNode(&s, scene::Rectangle(1, 1), "marker_aruco4x4_50_12", Vec3d(0, 2, -1));
  s.nodes[static_cast<std::size_t>(n)].scale = Vec3d(0.2);  // a 1 m square scaled to the printed 20 cm
  scene::AddNode(&s, scene::Rectangle(1, 1), "shelf", Vec3d(0));
  auto map = MarkerMapFromScene(s);
  ASSERT_TRUE(map.ok()) << map.status().message();
  ASSERT_EQ(map->markers.size(), 1u);
  EXPECT_EQ(map->markers[0].family, "aruco4x4_50");
  EXPECT_EQ(map->markers[0].id, 12);
  EXPECT_NEAR(map->markers[0].side_m, 0.2, 1e-6);
  ExpectNear(map->markers[0].corners[2], Vec3d(0.1, 1.9, -1), 1e-6);
}

TEST(MarkerMap, BadMarkerNodesAreNamedWithWhatIsWrong) {
  auto message = [](const scene::Scene& s) {
    auto map = MarkerMapFromScene(s);
    return map.ok() ? std::string("ok") : map.status().message();
  };
  scene::Scene none;
  scene::AddNode(&none, scene::Rectangle(1, 1), "poster", Vec3d(0));
  EXPECT_NE(
      message(none).find("the scene has no markers: name each printed marker's node marker_<family>_<id>"),
      std::string::npos)
      << message(none);
  scene::Scene oblong;
  scene::AddNode(&oblong, scene::Rectangle(0.2, 0.1), "marker_apriltag36h11_4", Vec3d(0));
  EXPECT_NE(message(oblong).find("scene node 'marker_apriltag36h11_4': a marker's mesh must be square"),
            std::string::npos)
      << message(oblong);
  scene::Scene twice;
  scene::AddNode(&twice, scene::Rectangle(0.1, 0.1), "marker_apriltag36h11_4", Vec3d(0));
  scene::AddNode(&twice, scene::Rectangle(0.1, 0.1), "marker_apriltag36h11_4", Vec3d(1, 0, 0));
  EXPECT_NE(message(twice).find("are both marker apriltag36h11 4"), std::string::npos) << message(twice);
  scene::Scene family;
  scene::AddNode(&family, scene::Rectangle(0.1, 0.1), "marker_qr_1", Vec3d(0));
  EXPECT_NE(message(family).find(
                "scene node 'marker_qr_1': unknown marker family 'qr' (expected one of aruco4x4_50"),
            std::string::npos)
      << message(family);
  // A name that only starts like a marker's (no id) is not one.
  scene::Scene almost;
  scene::AddNode(&almost, scene::Rectangle(0.1, 0.1), "marker_board", Vec3d(0));
  EXPECT_NE(message(almost).find("the scene has no markers"), std::string::npos) << message(almost);
}

}  // namespace
}  // namespace regard::tracking
