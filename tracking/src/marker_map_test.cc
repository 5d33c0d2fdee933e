#include "regard/tracking/marker_map.h"

#include <gtest/gtest.h>

#include "regard/scene/shapes.h"
#include "regard/testing/support.h"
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

TEST(MarkerMap, AFileGivesTheSameCornersAsTheSceneByCornersOrByCentreNormalAndUp) {
  // Marker 1 of the room by its centre, normal and up; marker 6 (on the left wall, facing +X) by
  // its corners as the scene has them: both equal the scene's map.
  const MarkerMap from_scene = *MarkerMapFromScene(test_frames::MarkerRoom(0.15));
  const auto path = testing::TempDir() / "markers.yaml";
  testing::WriteFile(path, R"(markers:
  - {family: apriltag36h11, id: 1, centre: [0, 1.3, -3.5], normal: [0, 0, 1], up: [0, 1, 0], side_m: 0.15}
  - family: apriltag36h11
    id: 6
    corners: [[-1.5, 1.675, -1.925], [-1.5, 1.675, -2.075], [-1.5, 1.525, -2.075], [-1.5, 1.525, -1.925]]
)");
  auto map = ReadMarkerMap(path.string());
  ASSERT_TRUE(map.ok()) << map.status().message();
  ASSERT_EQ(map->markers.size(), 2u);
  for (int id : {1, 6}) {
    const Marker* a = map->Find("apriltag36h11", id);
    const Marker* b = from_scene.Find("apriltag36h11", id);
    ASSERT_NE(a, nullptr);
    for (std::size_t k = 0; k < 4; ++k) ExpectNear(a->corners[k], b->corners[k], 1e-6);
    EXPECT_NEAR(a->side_m, 0.15, 1e-9);
    EXPECT_EQ(a->node, "");
  }
}

TEST(MarkerMap, ABadFileIsNamedWithItsLineAndKey) {
  auto message = [](const std::string& text) {
    const auto path = testing::TempDir() / "bad_markers.yaml";
    testing::WriteFile(path, text);
    auto map = ReadMarkerMap(path.string());
    return map.ok() ? std::string("ok") : map.status().message();
  };
  const std::string head = "markers:\n  - {family: apriltag36h11, id: 1, ";
  std::string m = message(head + "centre: [0, 1, 0], normal: [0, 0, 1], up: [0, 1, 0], side_mm: 0.1}\n");
  EXPECT_NE(m.find("bad_markers.yaml:2: markers[0].side_mm: unknown key; did you mean 'side_m'?"),
            std::string::npos)
      << m;
  m = message(head + "centre: [0, 1, 0], normal: [0, 0, 1], up: [0, 1, 0.5], side_m: 0.1}\n");
  EXPECT_NE(m.find(":2: markers[0].up: must be at right angles to the normal"), std::string::npos) << m;
  m = message(head + "corners: [[0, 0, 0], [0.2, 0, 0], [0.2, -0.1, 0], [0, -0.1, 0]]}\n");
  EXPECT_NE(m.find(":2: markers[0].corners: the four sides differ by more than 2 % (not a square)"),
            std::string::npos)
      << m;
  m = message(head + "corners: [[0, 0, 0], [0.1, 0, 0], [0.1, -0.1, 0]]}\n");
  EXPECT_NE(m.find("markers[0].corners: expected four [x, y, z]"), std::string::npos) << m;
  m = message(head + "centre: [0, 1, zero], normal: [0, 0, 1], up: [0, 1, 0], side_m: 0.1}\n");
  EXPECT_NE(m.find("markers[0].centre: expected [x, y, z] (metres), got a value that is not a number"),
            std::string::npos)
      << m;
  m = message(
      "markers:\n  - {family: apriltag36h11, id: 2, centre: [0, 1, 0], normal: [0, 0, 1], up: [0, 1, 0], "
      "side_m: 0.1}\n  - {family: apriltag36h11, id: 2, centre: [1, 1, 0], normal: [0, 0, 1], up: [0, 1, "
      "0], side_m: 0.1}\n");
  EXPECT_NE(m.find(":3: markers[1]: marker apriltag36h11 2 is listed twice"), std::string::npos) << m;
  m = message("markers:\n  - {family: tag36h11, id: 2}\n");
  EXPECT_NE(m.find(":2: markers[0].family: unknown family 'tag36h11'"), std::string::npos) << m;
  m = message("marker:\n  - {family: apriltag36h11, id: 2}\n");
  EXPECT_NE(m.find("expected a map with a list under 'markers'"), std::string::npos) << m;
  m = message("markers: [\n");
  EXPECT_NE(m.find("not valid YAML"), std::string::npos) << m;
  m = message("markers: " + std::string(60'000, '['));  // nested past any stack: an error, not a crash
  EXPECT_NE(m.find("not valid YAML"), std::string::npos) << m;
  EXPECT_FALSE(ReadMarkerMap((testing::TempDir() / "absent.yaml").string()).ok());
}

// The same markers from CSV, by centre or by corners; bad rows are named by line and column.
TEST(MarkerMap, ACsvFileByCentreOrByCorners) {
  const auto dir = regard::testing::TempDir();
  const std::string path = (dir / "markers.csv").string();
  regard::testing::WriteFile(path,
                             "family,id,cx,cy,cz,nx,ny,nz,ux,uy,uz,side_m\n"
                             "apriltag36h11,3,0,1.3,-3.5,0,0,1,0,1,0,0.15\n"
                             "apriltag36h11,6,-1.5,1.6,-2,1,0,0,0,1,0,0.15\n");
  auto map = ReadMarkerMap(path);
  ASSERT_TRUE(map.ok()) << map.status().message();
  ASSERT_EQ(map->markers.size(), 2u);
  ExpectNear(map->Find("apriltag36h11", 3)->corners[0], Vec3d(-0.075, 1.375, -3.5), 1e-12);
  ExpectNear(map->Find("apriltag36h11", 6)->corners[1], Vec3d(-1.5, 1.675, -2.075), 1e-12);
  regard::testing::WriteFile(path,
                             "family,id,tl_x,tl_y,tl_z,tr_x,tr_y,tr_z,br_x,br_y,br_z,bl_x,bl_y,bl_z\n"
                             "aruco4x4_50,1,-0.9,1.4,-3.5,-0.7,1.4,-3.5,-0.7,1.2,-3.5,-0.9,1.2,-3.5\n");
  map = ReadMarkerMap(path);
  ASSERT_TRUE(map.ok()) << map.status().message();
  EXPECT_NEAR(map->markers[0].side_m, 0.2, 1e-12);
  const auto error = [&](const std::string& text) {
    regard::testing::WriteFile(path, text);
    auto m = ReadMarkerMap(path);
    return m.ok() ? std::string() : m.status().message();
  };
  const std::string head = "family,id,cx,cy,cz,nx,ny,nz,ux,uy,uz,side_m\n";
  EXPECT_NE(
      error(head +
            "apriltag36h11,3,0,1.3,-3.5,0,0,1,0,1,0,0.15\napriltag36h11,3,0,1.9,-3.5,0,0,1,0,1,0,0.15\n")
          .find("markers.csv:3: marker apriltag36h11 3 is listed twice"),
      std::string::npos);
  EXPECT_NE(error(head + "apriltag36h11,3,0,1.3,-3.5,0,0,1,0,1,0.3,0.15\n")
                .find("markers.csv:2: up: must be at right angles"),
            std::string::npos);
  EXPECT_NE(error(head + "apriltag36h11,3,0,1.3,-3.5,0,0,1,0,1,0,wide\n")
                .find("markers.csv:2: side_m: expected a number, got 'wide'"),
            std::string::npos);
  EXPECT_NE(error(head + "qr,3,0,1.3,-3.5,0,0,1,0,1,0,0.15\n").find("markers.csv:2: family: unknown 'qr'"),
            std::string::npos);
  EXPECT_NE(error(head + "apriltag36h11,3,0,1.3\n").find("markers.csv:2: 4 columns, the header has 12"),
            std::string::npos);
  EXPECT_NE(error("id,x,y,z\n1,0,0,0\n").find("markers.csv:1: expected the header family,id,cx"),
            std::string::npos);
  EXPECT_NE(error("family,id,tl_x,tl_y,tl_z,tr_x,tr_y,tr_z,br_x,br_y,br_z,bl_x,bl_y,bl_z\n"
                  "aruco4x4_50,1,-0.9,1.4,-3.5,-0.6,1.4,-3.5,-0.7,1.2,-3.5,-0.9,1.2,-3.5\n")
                .find("markers.csv:2: corners: the four sides differ"),
            std::string::npos);
}

}  // namespace
}  // namespace regard::tracking
