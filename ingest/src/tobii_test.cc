// Tobii Pro Glasses 2 and 3 readers on the real recordings in ../shared/data.
#include <gtest/gtest.h>

#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

constexpr const char* kG2 =
    "tobii-glasses2-glassesviewer-demo/demo_data/projects/raoscyb/recordings/gzz7stc/segments/1/"
    "livedata.json.gz";
constexpr const char* kG3 = "eyedentify3d/Tobii_Pro_Glasses_3/calibration_1/gazedata.gz";

TEST(TobiiG3Reader, CountsLinesAndLoss) {
  REGARD_DATA_OR_SKIP(path, kG3);
  ASSERT_EQ(DetectFormat(path).value(), "tobii-g3");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 6547u);  // 6,547 lines ...
  std::int64_t empty = 0;
  for (const GazeSample& s : rec->samples)
    empty += !s.eye(Eye::kCombined).valid() && !s.eye(Eye::kLeft).valid() && !s.eye(Eye::kRight).valid();
  EXPECT_EQ(empty, 412);              // ... of which 412 have empty data
  EXPECT_EQ(rec->imu.size(), 8092u);  // imudata.gz beside it
}

TEST(TobiiG3Reader, FirstSampleInTheHeadFrame) {
  REGARD_DATA_OR_SKIP(path, kG3);
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok());
  const GazeSample& s = rec->samples.front();
  EXPECT_EQ(s.time, 6684000);  // 0.006684 s
  // eyeleft gazeorigin [28.49, -11.0, -25.17] mm (x to the wearer's left) -> (-0.02849, -0.011, 0.02517) m.
  const EyeSample& l = s.eye(Eye::kLeft);
  ASSERT_TRUE(l.valid());
  EXPECT_FLOAT_EQ(l.origin.x, -0.02849f);
  EXPECT_FLOAT_EQ(l.origin.y, -0.011f);
  EXPECT_FLOAT_EQ(l.origin.z, 0.02517f);
  const double n = std::sqrt(0.1463 * 0.1463 + 0.0633 * 0.0633 + 0.9872 * 0.9872);
  EXPECT_NEAR(l.direction.x, 0.1463 / n, 1e-6);
  EXPECT_NEAR(l.direction.y, -0.0633 / n, 1e-6);
  EXPECT_NEAR(l.direction.z, -0.9872 / n, 1e-6);
  EXPECT_FLOAT_EQ(l.pupil, 3.654f);
  EXPECT_FLOAT_EQ(s.eye(Eye::kRight).origin.x, 0.03176f);  // the right eye is at +x
  // gaze3d [-8005.28, -1881.97, 52842.83] mm -> point of regard in metres.
  EXPECT_NEAR(s.point_of_regard.x, 8.00528, 1e-4);
  EXPECT_NEAR(s.point_of_regard.z, -52.84283, 1e-3);
}

TEST(TobiiG2Reader, MergesGazeIndicesAndMatchesTheRecordingsValidCount) {
  REGARD_DATA_OR_SKIP(path, kG2);
  ASSERT_EQ(DetectFormat(path).value(), "tobii-g2");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  // recording.json: 1,424 eye-tracking samples, 1,331 valid (gp status 0).
  EXPECT_EQ(rec->samples.size(), 1424u);
  std::int64_t valid = 0, left = 0, right = 0;
  for (const GazeSample& s : rec->samples) {
    valid += s.eye(Eye::kCombined).valid();
    left += s.eye(Eye::kLeft).valid();
    right += s.eye(Eye::kRight).valid();
  }
  EXPECT_EQ(valid, 1331);
  EXPECT_EQ(left, 1329);
  EXPECT_EQ(right, 1315);
  EXPECT_EQ(rec->imu.size(), 2966u + 2685u);   // ac + gy lines
  EXPECT_EQ(rec->markers.size(), 33u);         // sync-port lines
  const GazeSample& s = rec->samples.front();  // gidx 2765
  EXPECT_EQ(s.time, 484678568000);
  EXPECT_FLOAT_EQ(s.eye(Eye::kLeft).origin.x, -0.02772f);
  EXPECT_FLOAT_EQ(s.eye(Eye::kLeft).pupil, 5.40f);
  EXPECT_NEAR(s.point_of_regard.z, -0.66947, 1e-6);
  EXPECT_FLOAT_EQ(s.eye(Eye::kCombined).plane.x, 0.5234f);
}

}  // namespace
}  // namespace regard::ingest
