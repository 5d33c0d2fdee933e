#include "regard/fixations/angles.h"

#include <gtest/gtest.h>

namespace regard::fixations {
namespace {

// Two eyes looking at `dir` (head frame), with the head turning about +Y at `head_deg_s`.
Recording Turning(double head_deg_s, bool counter_rotate_eyes, int n = 200, double rate = 200) {
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kRay);
  rec.samples.Configure(Eye::kRight, field::kRay);
  for (int i = 0; i < n; ++i) {
    const double t = i / rate;
    const double yaw = DegToRad(head_deg_s * t);
    GazeSample s;
    s.time = FromSeconds(t);
    // In the head frame the eyes turn the other way, so the world gaze stays on -Z.
    const Vec3d d =
        counter_rotate_eyes ? glm::angleAxis(-yaw, Vec3d(0, 1, 0)) * Vec3d(0, 0, -1) : Vec3d(0, 0, -1);
    for (Eye e : {Eye::kLeft, Eye::kRight}) {
      s.eye(e).direction = Vec3f(d);
      s.eye(e).status = SampleStatus::kValid;
    }
    rec.samples.Append(s);
    rec.head_poses.push_back({s.time, Rigid3d{glm::angleAxis(yaw, Vec3d(0, 1, 0)), Vec3d(0, 1.6, 0)}});
  }
  return rec;
}

TEST(ComputeGazeAngles, WorldFrameIsTheDefaultWithHeadPosesAndCancelsTheVor) {
  Recording rec = Turning(60, true);
  auto world = ComputeGazeAngles(rec);
  ASSERT_TRUE(world.ok()) << world.status().ToString();
  EXPECT_EQ(world->frame, GazeFrame::kWorld);
  for (std::size_t i = 0; i < world->size(); ++i)
    EXPECT_LT(AngleBetween(world->direction[i], Vec3f(0, 0, -1)), 1e-5);
  AngleOptions head;
  head.frame = GazeFrame::kHead;
  auto in_head = ComputeGazeAngles(rec, head);
  ASSERT_TRUE(in_head.ok());
  // After 0.5 s at 60°/s the eyes have turned 30° in the head.
  EXPECT_NEAR(RadToDeg(AngleBetween(in_head->direction[100], Vec3f(0, 0, -1))), 30.0, 1e-3);
  EXPECT_EQ(in_head->sample_period, 5 * kNanosecondsPerMillisecond);
}

TEST(ComputeGazeAngles, MeanOfValidEyesAndStatusOfInvalidOnes) {
  Recording rec;
  rec.samples.Configure(Eye::kLeft, field::kDirection);
  rec.samples.Configure(Eye::kRight, field::kDirection);
  GazeSample s;
  s.eye(Eye::kLeft).direction = Vec3f(0, 0, -1);
  s.eye(Eye::kRight).direction = glm::normalize(Vec3f(0.1f, 0, -1));
  s.eye(Eye::kLeft).status = s.eye(Eye::kRight).status = SampleStatus::kValid;
  rec.samples.Append(s);  // both valid: mean
  s.time = 1;
  s.eye(Eye::kRight).status = SampleStatus::kLoss;
  rec.samples.Append(s);  // one valid: that one
  s.time = 2;
  s.eye(Eye::kLeft).status = SampleStatus::kBlink;
  rec.samples.Append(s);  // none valid, one blinking: blink
  auto a = ComputeGazeAngles(rec);
  ASSERT_TRUE(a.ok());
  EXPECT_NEAR(RadToDeg(AngleBetween(a->direction[0], Vec3f(0, 0, -1))), RadToDeg(std::atan(0.1)) / 2, 1e-3);
  EXPECT_EQ(a->direction[1], Vec3f(0, 0, -1));
  EXPECT_EQ(a->status[2], SampleStatus::kBlink);
  EXPECT_TRUE(std::isnan(a->direction[2].x));
}

TEST(ComputeGazeAngles, ErrorsSayWhatIsMissing) {
  Recording pixels;
  pixels.info.source_file = "s.asc";
  pixels.info.plane = PlaneKind::kScreenPixels;
  pixels.samples.Configure(Eye::kLeft, field::kPlane);
  auto r = ComputeGazeAngles(pixels);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(),
            "s.asc: no gaze directions to classify (screen pixels need the screen geometry: --screen or the "
            "mapping's screen)");
  Recording no_pose = Turning(0, false, 3);
  no_pose.head_poses.clear();
  AngleOptions world;
  world.frame = GazeFrame::kWorld;
  EXPECT_NE(ComputeGazeAngles(no_pose, world).status().message().find("needs head poses"), std::string::npos);
}

TEST(ComputeGazeAngles, VendorBlinkEventsMarkTheirSamples) {
  Recording rec = Turning(0, false, 20);
  VendorEvent blink;
  blink.kind = EventKind::kBlink;
  blink.start = FromSeconds(5 / 200.0);
  blink.end = FromSeconds(8 / 200.0);
  rec.events.push_back(blink);
  auto a = ComputeGazeAngles(rec);
  ASSERT_TRUE(a.ok());
  int blinks = 0;
  for (SampleStatus s : a->status) blinks += s == SampleStatus::kBlink;
  EXPECT_EQ(blinks, 4);  // samples 5, 6, 7, 8
  EXPECT_EQ(a->status[4], SampleStatus::kValid);
  AngleOptions ignore;
  ignore.vendor_blinks = false;
  EXPECT_EQ(ComputeGazeAngles(rec, ignore)->status[6], SampleStatus::kValid);
}

TEST(HeadPoseAt, InterpolatesAndRefusesOutsideOrAcrossLongGaps) {
  std::vector<PoseSample> poses = {
      {0, Rigid3d{Quatd(1, 0, 0, 0), Vec3d(0)}},
      {100, Rigid3d{glm::angleAxis(DegToRad(10), Vec3d(0, 1, 0)), Vec3d(1, 0, 0)}}};
  auto mid = HeadPoseAt(poses, 50);
  ASSERT_TRUE(mid.has_value());
  EXPECT_NEAR(RadToDeg(glm::angle(mid->rotation)), 5.0, 1e-9);
  EXPECT_NEAR(mid->translation.x, 0.5, 1e-12);
  EXPECT_FALSE(HeadPoseAt(poses, 101).has_value());
  EXPECT_FALSE(HeadPoseAt(poses, 50, /*max_gap=*/10).has_value());
}

}  // namespace
}  // namespace regard::fixations
