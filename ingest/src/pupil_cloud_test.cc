// Pupil Cloud reader on the real Pupil Invisible export in ../shared/data/eyedentify3d.
#include <gtest/gtest.h>

#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

TEST(PupilCloudReader, TrampolineCountsAndCompanions) {
  REGARD_DATA_OR_SKIP(path, "eyedentify3d/Pupil_Invisible/trampoline_01/gaze.csv");
  ASSERT_EQ(DetectFormat(path).value(), "pupil-cloud");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 8567u);
  EXPECT_EQ(rec->imu.size(), 8346u);
  std::int64_t fixations = 0, blinks = 0, blink_samples = 0;
  for (const VendorEvent& e : rec->events) {
    fixations += e.kind == EventKind::kFixation;
    blinks += e.kind == EventKind::kBlink;
  }
  for (const GazeSample& s : rec->samples)
    blink_samples += s.eye(Eye::kCombined).status == SampleStatus::kBlink;
  EXPECT_EQ(fixations, 63);  // 63 distinct fixation ids, each one run of samples
  EXPECT_EQ(blinks, 38);     // blinks.csv
  EXPECT_EQ(blink_samples, 2376);
  // The first blink in blinks.csv: 1650316509890344895 .. 1650316510218367895 ns, 328 ms.
  const VendorEvent* first_blink = nullptr;
  for (const VendorEvent& e : rec->events)
    if (e.kind == EventKind::kBlink && !first_blink) first_blink = &e;
  ASSERT_NE(first_blink, nullptr);
  EXPECT_EQ(first_blink->start, 1650316509890344895);
  EXPECT_EQ(first_blink->end, 1650316510218367895);
  EXPECT_EQ(first_blink->duration_ms, 328);
}

TEST(PupilCloudReader, FirstSampleKeepsNanosecondsAndConvertsAzimuthElevation) {
  REGARD_DATA_OR_SKIP(path, "eyedentify3d/Pupil_Invisible/trampoline_01/gaze.csv");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok());
  const GazeSample& s = rec->samples.front();
  EXPECT_EQ(s.time, 1650316509598345895);
  const EyeSample& c = s.eye(Eye::kCombined);
  ASSERT_TRUE(c.valid());
  EXPECT_FLOAT_EQ(c.plane.x, 284.451f);
  // azimuth -19.835° (left), elevation -15.465° (down): x < 0, y < 0, looking along -z.
  const double az = DegToRad(-19.83485199373903), el = DegToRad(-15.464591180790238);
  EXPECT_NEAR(c.direction.x, std::sin(az) * std::cos(el), 1e-6);
  EXPECT_NEAR(c.direction.y, std::sin(el), 1e-6);
  EXPECT_NEAR(c.direction.z, -std::cos(az) * std::cos(el), 1e-6);
  // IMU: gyro 5.182927 deg/s -> rad/s, acceleration -0.797241 g -> m/s².
  EXPECT_NEAR(rec->imu.front().gyro.x, DegToRad(5.182927), 1e-7);
  EXPECT_NEAR(rec->imu.front().accel.y, -0.797241 * 9.80665, 1e-5);
  EXPECT_FALSE(rec->imu.front().orientation.has_value());  // quaternion columns are empty
}

}  // namespace
}  // namespace regard::ingest

namespace regard::ingest {
namespace {

TEST(ResolveRecordingPath, AnExportFolderResolvesToItsGazeFile) {
  REGARD_DATA_OR_SKIP(dir, "eyedentify3d/Pupil_Invisible/trampoline_01");
  auto p = ResolveRecordingPath(dir);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->filename(), "gaze.csv");
  auto rec = ReadRecording(dir);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 8567u);
  auto empty = ResolveRecordingPath(testing::TempDir());
  EXPECT_EQ(empty.status().code(), StatusCode::kNotFound);
  EXPECT_NE(empty.status().message().find("a folder without a recording (looked for gaze_positions.csv"),
            std::string::npos);
}

}  // namespace
}  // namespace regard::ingest
