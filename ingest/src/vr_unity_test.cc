// SRanipal (HTC Vive Pro Eye) and Pico readers on the real logs in ../shared/data/eyedentify3d,
// and the Unity frame conversion on closed-form cases.
#include <gtest/gtest.h>

#include "frames.h"
#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

TEST(UnityEuler, YawTurnsTheSameWayInBothWorlds) {
  // Unity yaw +90° turns the head's forward (+z in Unity) toward Unity +x (the right).
  // In regard's frames the head's forward is -z and must turn toward +x as well.
  Quatd q = detail::UnityEulerToRotation(0, 90, 0);
  Vec3d fwd = q * Vec3d(0, 0, -1);
  EXPECT_NEAR(fwd.x, 1.0, 1e-12);
  EXPECT_NEAR(fwd.z, 0.0, 1e-12);
  // Unity pitch +30° (x) looks down: forward gets a negative y.
  Vec3d down = detail::UnityEulerToRotation(30, 0, 0) * Vec3d(0, 0, -1);
  EXPECT_NEAR(down.y, -0.5, 1e-12);
  // Order z, x, y: a point on Unity's +x axis after (x=90, y=0, z=90): z first sends +x to +y,
  // then x=90 sends +y to +z (Unity forward) -> regard's -z.
  Vec3d p = detail::UnityEulerToRotation(90, 0, 90) * Vec3d(1, 0, 0);
  EXPECT_NEAR(p.z, -1.0, 1e-12);
}

TEST(SranipalReader, CountsValidAndClosedPerEye) {
  REGARD_DATA_OR_SKIP(path, "eyedentify3d/HTC_Vive_Pro/TESTNA01_2D_Fist3.csv");
  ASSERT_EQ(DetectFormat(path).value(), "sranipal");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  ASSERT_EQ(rec->samples.size(), 1518u);
  ASSERT_EQ(rec->head_poses.size(), 1518u);
  std::int64_t valid[2] = {0, 0}, closed[2] = {0, 0};
  for (const GazeSample& s : rec->samples)
    for (int e = 0; e < 2; ++e) {
      valid[e] += s.eyes[static_cast<std::size_t>(e)].valid();
      closed[e] += s.eyes[static_cast<std::size_t>(e)].status == SampleStatus::kClosed;
    }
  // Counted independently from the file: validity bits 0 and 1 set and not closed (openness < 0.1).
  EXPECT_EQ(valid[0], 1305);
  EXPECT_EQ(valid[1], 1308);
  EXPECT_EQ(closed[0], 97);
  EXPECT_EQ(closed[1], 152);
}

TEST(SranipalReader, FirstRowTimeEyesAndHeadPose) {
  REGARD_DATA_OR_SKIP(path, "eyedentify3d/HTC_Vive_Pro/TESTNA01_2D_Fist3.csv");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok());
  const GazeSample& s = rec->samples.front();
  // 638342794000115346 .NET ticks = 2023-10-27 ... UTC; exact in ns since the Unix epoch.
  EXPECT_EQ(s.time, (638342794000115346 - 621355968000000000) * 100);
  // gaze_origin_L.x = +39.07 mm (SRanipal x points to the wearer's left) -> -0.03907 m.
  EXPECT_FLOAT_EQ(s.eye(Eye::kLeft).origin.x, -0.03906778f);
  EXPECT_GT(s.eye(Eye::kRight).origin.x, 0.0f);
  EXPECT_NEAR(s.eye(Eye::kLeft).direction.z, -0.9849854 / glm::length(Vec3d(0.1235046, 0.1205444, 0.9849854)),
              1e-6);
  // helmet_pos (0.9747, 1.1780, 0.5525) in Unity -> z mirrored.
  const PoseSample& p = rec->head_poses.front();
  EXPECT_DOUBLE_EQ(p.world_from_head.translation.x, 0.9747);
  EXPECT_DOUBLE_EQ(p.world_from_head.translation.y, 1.1780);
  EXPECT_DOUBLE_EQ(p.world_from_head.translation.z, -0.5525);
  Quatd expect = detail::UnityEulerToRotation(4.7372, 356.6699, 3.5376);
  EXPECT_NEAR(std::abs(glm::dot(p.world_from_head.rotation, expect)), 1.0, 1e-12);
}

TEST(PicoReader, CombinedRayBlinksAndLookedAtLabels) {
  REGARD_DATA_OR_SKIP(path, "eyedentify3d/Pico_Neo_3_Pro/boxing_VR.csv");
  ASSERT_EQ(DetectFormat(path).value(), "pico");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  ASSERT_EQ(rec->samples.size(), 492u);
  std::int64_t blink = 0;
  for (const GazeSample& s : rec->samples) blink += s.eye(Eye::kCombined).status == SampleStatus::kBlink;
  EXPECT_EQ(blink, 6);  // both eyes blinking in 6 rows
  ASSERT_EQ(rec->labels.size(), 1u);
  const SampleLabels& l = rec->labels[0];
  EXPECT_EQ(l.name, "NameOfLookedObject");
  EXPECT_EQ(l.dictionary.size(), 1u + 8u);  // "" + 8 distinct objects
  ASSERT_EQ(l.codes.size(), 492u);
  EXPECT_EQ(l.dictionary[l.codes[0]], "poitrine");
  std::int64_t chest = 0;
  for (auto c : l.codes) chest += l.dictionary[c] == "poitrine";
  EXPECT_EQ(chest, 161);
  // First row: Combine Eye Gaze Vector (0.0133, 0.2678, 0.9634) in Unity's head frame.
  const EyeSample c = rec->samples.front().eye(Eye::kCombined);
  const double n = glm::length(Vec3d(0.0133, 0.2678, 0.9634));
  EXPECT_NEAR(c.direction.y, 0.2678 / n, 1e-6);
  EXPECT_NEAR(c.direction.z, -0.9634 / n, 1e-6);
  EXPECT_EQ(rec->samples.front().time, 11111110);  // Timeline 0.01111111 s
}

}  // namespace
}  // namespace regard::ingest
