#include "regard/core/sample_columns.h"

#include <gtest/gtest.h>

#include <cmath>

namespace regard {
namespace {

// A binocular recording with rays and pupils, a combined 2D signal, and a label channel.
Recording Planted() {
  Recording r;
  r.samples.Configure(Eye::kLeft, field::kRay | field::kPupil);
  r.samples.Configure(Eye::kCombined, field::kPlane);
  for (int i = 0; i < 5; ++i) {
    GazeSample s;
    s.time = 1000 + i * 4;
    s.eye(Eye::kLeft).origin = Vec3f(0.03f, 0, 0);
    s.eye(Eye::kLeft).direction = Vec3f(0.1f * static_cast<float>(i), 0.2f, -1);
    s.eye(Eye::kLeft).pupil = 3.0f + static_cast<float>(i);
    s.eye(Eye::kLeft).status = i == 3 ? SampleStatus::kBlink : SampleStatus::kValid;
    s.eye(Eye::kCombined).plane = Vec2f(static_cast<float>(i), -static_cast<float>(i));
    s.eye(Eye::kCombined).status = SampleStatus::kValid;
    r.samples.Append(s);
  }
  r.labels.push_back({"coder", {"", "fix", "sac"}, {1, 1, 2, 0, 1}});
  return r;
}

TEST(SampleColumns, NamesTheFieldsEachSignalRecordsInOrder) {
  const Recording r = Planted();
  std::vector<std::string> names;
  for (const SampleColumn& c : SampleColumns(r)) names.push_back(c.name);
  const std::vector<std::string> expected = {
      "time_ns",          "left_status",      "left_origin_x",    "left_origin_y", "left_origin_z",
      "left_direction_x", "left_direction_y", "left_direction_z", "left_pupil",    "combined_status",
      "combined_plane_x", "combined_plane_y", "label_coder"};
  EXPECT_EQ(names, expected);
}

TEST(SampleColumns, ReadTheRecordingsOwnValuesThroughTheirStrides) {
  const Recording r = Planted();
  const std::vector<SampleColumn> cols = SampleColumns(r);
  ASSERT_EQ(cols.size(), 13u);
  EXPECT_EQ(cols[0].at<Timestamp>(4), 1016);
  EXPECT_EQ(cols[1].at<SampleStatus>(3), SampleStatus::kBlink);
  EXPECT_EQ(cols[5].stride, sizeof(Vec3f));
  EXPECT_FLOAT_EQ(cols[5].at<float>(3), 0.3f);    // left_direction_x of sample 3
  EXPECT_FLOAT_EQ(cols[6].at<float>(3), 0.2f);    // its y, 4 bytes further
  EXPECT_FLOAT_EQ(cols[8].at<float>(2), 5.0f);    // left_pupil
  EXPECT_FLOAT_EQ(cols[11].at<float>(4), -4.0f);  // combined_plane_y
  EXPECT_EQ(cols[12].at<std::uint32_t>(2), 2u);
  ASSERT_NE(cols[12].dictionary, nullptr);
  EXPECT_EQ((*cols[12].dictionary)[2], "sac");
  for (const SampleColumn& c : cols) EXPECT_EQ(c.size, 5u);
}

}  // namespace
}  // namespace regard
