// Pupil Core reader on real Pupil Player exports (../shared/data/pupil-core-tutorials).
#include <gtest/gtest.h>

#include "regard/ingest/ingest.h"
#include "regard/testing/support.h"

namespace regard::ingest {
namespace {

std::int64_t CountStatus(const Recording& r, Eye e, SampleStatus s) {
  std::int64_t n = 0;
  for (const GazeSample& g : r.samples) n += g.eye(e).status == s;
  return n;
}

TEST(PupilCoreReader, Tutorial10CountsEyesAndVendorEvents) {
  REGARD_DATA_OR_SKIP(path, "pupil-core-tutorials/tutorial10_export/gaze_positions.csv");
  ASSERT_EQ(DetectFormat(path).value(), "pupil-core");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 2054u);
  // 294 monocular rows of eye 0 (the right eye) and 171 of eye 1 (the left eye).
  EXPECT_EQ(CountStatus(*rec, Eye::kLeft, SampleStatus::kNotRecorded), 294);
  EXPECT_EQ(CountStatus(*rec, Eye::kRight, SampleStatus::kNotRecorded), 171);
  // fixations.csv: 36 fixations with ids 65..100; blinks.csv: 3 blinks.
  std::int64_t fixations = 0, blinks = 0;
  for (const VendorEvent& e : rec->events) {
    fixations += e.kind == EventKind::kFixation;
    blinks += e.kind == EventKind::kBlink;
  }
  EXPECT_EQ(fixations, 36);
  EXPECT_EQ(blinks, 3);
  const VendorEvent& first = rec->events.front();
  EXPECT_EQ(first.vendor_id, 65);
  EXPECT_EQ(first.start, 329367872860500);  // 329367.8728605 s
  EXPECT_DOUBLE_EQ(first.duration_ms, 202.7644999907352);
  EXPECT_NEAR(first.dispersion_deg, 1.3250615347918457, 1e-15);
  // gaze_point_3d (-3.081, -0.895, 133.389) mm in the scene camera -> head frame metres.
  EXPECT_NEAR(first.point_of_regard.x, -0.0030810223717447003, 1e-9);
  EXPECT_NEAR(first.point_of_regard.y, 0.0008953849025213014, 1e-9);
  EXPECT_NEAR(first.point_of_regard.z, -0.13338907096380365, 1e-9);
}

TEST(PupilCoreReader, FirstRowValuesInTheHeadFrame) {
  REGARD_DATA_OR_SKIP(path, "pupil-core-tutorials/tutorial10_export/gaze_positions.csv");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok());
  const GazeSample& s = rec->samples.front();
  EXPECT_EQ(s.time, 329367897894000);
  EXPECT_FLOAT_EQ(s.confidence, 0.9800581474643524f);
  // eye 0 = right eye: centre (17.96, 14.89, -24.29) mm, normal (-0.1314, -0.1252, 0.9834).
  const EyeSample& r = s.eye(Eye::kRight);
  ASSERT_TRUE(r.valid());
  EXPECT_FLOAT_EQ(r.origin.x, 0.01796061418452905f);
  EXPECT_FLOAT_EQ(r.origin.y, -0.01488838859452435f);
  EXPECT_FLOAT_EQ(r.origin.z, 0.024288193628464853f);
  EXPECT_NEAR(r.direction.x, -0.13137130411099512, 1e-6);
  EXPECT_NEAR(r.direction.y, 0.1251803764196246, 1e-6);
  EXPECT_NEAR(r.direction.z, -0.9833979122489623, 1e-6);
  // eye 1 = left eye, 57 mm to the left of the right eye.
  const EyeSample& l = s.eye(Eye::kLeft);
  ASSERT_TRUE(l.valid());
  EXPECT_NEAR(l.origin.x, -0.03935721110627547, 1e-7);
  EXPECT_NEAR(l.direction.x, 0.22751413009884172, 1e-6);
  // norm_pos y is flipped to a top-left origin.
  EXPECT_NEAR(s.eye(Eye::kCombined).plane.y, 1.0 - 0.48943624382641693, 1e-6);
}

TEST(PupilCoreReader, OlderExportPutsMonocularEyeOneInTheZeroColumns) {
  REGARD_DATA_OR_SKIP(path, "pupil-core-tutorials/tutorial05/gaze_positions.csv");
  auto rec = ReadRecording(path);
  ASSERT_TRUE(rec.ok()) << rec.status().ToString();
  EXPECT_EQ(rec->samples.size(), 9302u);
  // 1,647 monocular rows: 730 of eye 0 (right), 917 of eye 1 (left), all in the *0 columns.
  EXPECT_EQ(CountStatus(*rec, Eye::kLeft, SampleStatus::kNotRecorded), 730);
  EXPECT_EQ(CountStatus(*rec, Eye::kRight, SampleStatus::kNotRecorded), 917);
  // The first eye-1-only row (1216.323906-1): its eye is the left one, centre x = -39.04 mm.
  bool found = false;
  for (const GazeSample& s : rec->samples) {
    if (s.time != 1216323906000) continue;
    found = true;
    EXPECT_EQ(s.eye(Eye::kRight).status, SampleStatus::kNotRecorded);
    EXPECT_NEAR(s.eye(Eye::kLeft).origin.x, -0.039039407883294786, 1e-7);
  }
  EXPECT_TRUE(found);
}

TEST(PupilCoreReader, LowConfidenceFollowsTheOption) {
  REGARD_DATA_OR_SKIP(path, "pupil-core-tutorials/tutorial10_export/gaze_positions.csv");
  IngestOptions o;
  o.min_confidence = 0.0;
  auto all = ReadRecording(path, o);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(CountStatus(*all, Eye::kCombined, SampleStatus::kLowConfidence), 0);
  auto strict = ReadRecording(path);
  EXPECT_EQ(CountStatus(*strict, Eye::kCombined, SampleStatus::kLowConfidence), 441);
}

}  // namespace
}  // namespace regard::ingest
