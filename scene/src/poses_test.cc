#include "regard/scene/poses.h"

#include <gtest/gtest.h>

#include "regard/scene/shapes.h"
#include "regard/testing/support.h"

namespace regard::scene {
namespace {

TEST(ReadPoseFile, CsvAndJsonWithOffsetAndDrift) {
  const auto dir = testing::TempDir();
  testing::WriteFile(dir / "p.csv",
                     "time_s,node,px,py,pz,qx,qy,qz,qw\n"
                     "1.0,Bottle,0,1,-2,0,0,0,1\n"
                     "2.0,Bottle,0.5,1,-2,0,0.7071068,0,0.7071068\n"
                     "1.5,Cart,3,0,0,0,0,0,2\n");
  PoseFileOptions o;
  o.offset_ms = 250;
  o.drift_ppm = 1000;  // the pose clock runs 0.1 % slow
  auto p = ReadPoseFile((dir / "p.csv").string(), o);
  ASSERT_TRUE(p.ok()) << p.status().message();
  ASSERT_EQ(p->size(), 2u);
  const TimedPoses& b = p->at("Bottle");
  ASSERT_EQ(b.time.size(), 2u);
  EXPECT_EQ(b.time[1], FromSeconds(2.0 * 1.001 + 0.25));
  EXPECT_EQ(b.world_from_node[1].translation, Vec3d(0.5, 1, -2));
  EXPECT_NEAR(glm::angle(b.world_from_node[1].rotation), kPi / 2, 1e-6);
  EXPECT_DOUBLE_EQ(glm::length(p->at("Cart").world_from_node[0].rotation), 1.0);  // normalized
  testing::WriteFile(
      dir / "p.json",
      "[{\"time_s\": 0.5, \"node\": \"head\", \"position\": [0, 1.6, 0], \"rotation\": [0, 0, 0, 1]}]");
  auto j = ReadPoseFile((dir / "p.json").string(), {});
  ASSERT_TRUE(j.ok()) << j.status().message();
  EXPECT_EQ(j->at("head").time[0], FromSeconds(0.5));
}

TEST(ReadPoseFile, PosesInATrackersFrameAreBroughtIntoTheWorld) {
  const auto dir = testing::TempDir();
  testing::WriteFile(dir / "p.csv",
                     "time_s,node,px,py,pz,qx,qy,qz,qw\n"
                     "1.0,head,1,1.6,0,0,0,0,1\n");
  PoseFileOptions o;
  WorldFromTracker w;
  w.rigid = {glm::angleAxis(kPi / 2, Vec3d(0, 1, 0)), Vec3d(10, 0, 0)};  // 90° about +Y, then 10 m along x
  o.world_from_tracker = w;
  auto p = ReadPoseFile((dir / "p.csv").string(), o);
  ASSERT_TRUE(p.ok()) << p.status().message();
  const Rigid3d& head = p->at("head").world_from_node[0];
  // (1, 1.6, 0) turned 90° about +Y is (0, 1.6, −1); then shifted to (10, 1.6, −1).
  EXPECT_NEAR(head.translation.x, 10.0, 1e-12);
  EXPECT_NEAR(head.translation.y, 1.6, 1e-12);
  EXPECT_NEAR(head.translation.z, -1.0, 1e-12);
  EXPECT_NEAR(glm::angle(head.rotation), kPi / 2, 1e-9);  // the head turned with the frame
}

TEST(ReadPoseFile, PupilHeadPoseExportTurnsCameraAxesIntoTheHeadFrame) {
  const auto dir = testing::TempDir();
  // Identity Rodrigues vector: the camera looks along the model's +Z with its y down; the head
  // frame's forward (-Z) is then the model's +Z and its up (+Y) the model's -Y.
  testing::WriteFile(
      dir / "head_pose_tracker_poses.csv",
      "timestamp,rotation_x,rotation_y,rotation_z,translation_x,translation_y,translation_z,pitch,yaw,roll\n"
      "100.0,0,0,0,2,0,-10,0,0,0\n");
  PoseFileOptions o;
  auto missing = ReadPoseFile((dir / "head_pose_tracker_poses.csv").string(), o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("--pupil-marker-size-m"), std::string::npos);
  o.pupil_marker_size_m = 0.05;
  auto p = ReadPoseFile((dir / "head_pose_tracker_poses.csv").string(), o);
  ASSERT_TRUE(p.ok()) << p.status().message();
  const Rigid3d& h = p->at("head").world_from_node[0];
  EXPECT_NEAR(glm::distance(h.translation, Vec3d(0.1, 0, -0.5)), 0, 1e-12);
  EXPECT_NEAR(glm::distance(h.Rotate(Vec3d(0, 0, -1)), Vec3d(0, 0, 1)), 0, 1e-12);
  EXPECT_NEAR(glm::distance(h.Rotate(Vec3d(0, 1, 0)), Vec3d(0, -1, 0)), 0, 1e-12);
  EXPECT_EQ(p->at("head").time[0], FromSeconds(100.0));
}

TEST(ReadNodeTracks, MapsNamesToNodesAndNamesAStranger) {
  Scene s;
  s.source_file = "shop.glb";
  AddNode(&s, Rectangle(1, 1), "Bottle", Vec3d(0.0));
  const auto dir = testing::TempDir();
  testing::WriteFile(dir / "t.csv", "time_s,node,px,py,pz,qx,qy,qz,qw\n1,Bottle,0,1,0,0,0,0,1\n");
  auto t = ReadNodeTracks(s, (dir / "t.csv").string());
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->size(), 1u);
  EXPECT_EQ((*t)[0].node, 0);
  EXPECT_EQ(
      ToPoseSamples(ReadPoseFile((dir / "t.csv").string(), {})->at("Bottle"))[0].world_from_head.translation,
      Vec3d(0, 1, 0));
  testing::WriteFile(dir / "u.csv", "time_s,node,px,py,pz,qx,qy,qz,qw\n1,Botle,0,1,0,0,0,0,1\n");
  auto u = ReadNodeTracks(s, (dir / "u.csv").string());
  ASSERT_FALSE(u.ok());
  EXPECT_NE(u.status().message().find("node 'Botle' is not in shop.glb"), std::string::npos)
      << u.status().message();
}

TEST(ReadPoseFile, BadFilesNameTheLine) {
  const auto dir = testing::TempDir();
  struct Case {
    const char* text;
    const char* says;
  } cases[] = {
      {"time,node,px,py,pz,qx,qy,qz,qw\n", "expected the header time_s,node"},
      {"time_s,node,x,py,pz,qx,qy,qz,qw\n", "column 3: expected 'px', got 'x'"},
      {"time_s,node,px,py,pz,qx,qy,qz,qw\n1,A,0,0,zero,0,0,0,1\n",
       ":2: column 5: expected a number, got 'zero'"},
      {"time_s,node,px,py,pz,qx,qy,qz,qw\n1,A,0,0,0,0,0,0,0\n", ":2: the quaternion has zero length"},
      {"time_s,node,px,py,pz,qx,qy,qz,qw\n2,A,0,0,0,0,0,0,1\n1,A,0,0,0,0,0,0,1\n", ":3: time goes backward"},
      {"time_s,node,px,py,pz,qx,qy,qz,qw\n1,A,0,0\n", ":2: expected 9 fields, got 4"},
      {"[{\"time_s\": 1, \"node\": \"A\", \"position\": [0, 0]}]",
       "[0]: position: expected an array of 3 numbers"},
  };
  for (const Case& c : cases) {
    testing::WriteFile(dir / "bad.csv", c.text);
    auto r = ReadPoseFile((dir / "bad.csv").string(), {});
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_NE(r.status().message().find(c.says), std::string::npos) << r.status().message();
    EXPECT_NE(r.status().message().find("bad.csv"), std::string::npos);
  }
}

}  // namespace
}  // namespace regard::scene
