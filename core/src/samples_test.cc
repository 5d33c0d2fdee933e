#include "regard/core/samples.h"

#include <gtest/gtest.h>

namespace regard {
namespace {

GazeSample Sample(Timestamp t, float x) {
  GazeSample s;
  s.time = t;
  s.eye(Eye::kLeft).plane = Vec2f(x, 2 * x);
  s.eye(Eye::kLeft).pupil = 900;
  s.eye(Eye::kLeft).direction = Vec3f(0, 0, -1);  // not configured: dropped
  s.eye(Eye::kLeft).status = SampleStatus::kValid;
  s.eye(Eye::kRight).status = SampleStatus::kValid;  // right not configured: dropped
  return s;
}

TEST(GazeSamples, StoresOnlyConfiguredColumnsAndGathersThemBack) {
  GazeSamples s;
  s.Configure(Eye::kLeft, field::kPlane | field::kPupil);
  for (int i = 0; i < 4; ++i) s.Append(Sample(i * 1000, static_cast<float>(i)));
  ASSERT_EQ(s.size(), 4u);
  EXPECT_TRUE(s.has(Eye::kLeft));
  EXPECT_FALSE(s.has(Eye::kRight));
  EXPECT_TRUE(s.eye(Eye::kLeft).direction.empty());
  EXPECT_EQ(s.eye(Eye::kLeft).plane.size(), 4u);
  GazeSample g = s[2];
  EXPECT_EQ(g.time, 2000);
  EXPECT_EQ(g.eye(Eye::kLeft).plane.y, 4.0f);
  EXPECT_EQ(g.eye(Eye::kLeft).pupil, 900.0f);
  EXPECT_TRUE(std::isnan(g.eye(Eye::kLeft).direction.x));
  EXPECT_EQ(g.eye(Eye::kRight).status, SampleStatus::kNotRecorded);
  int n = 0;
  for (const GazeSample& x : s) n += x.eye(Eye::kLeft).valid();
  EXPECT_EQ(n, 4);
}

TEST(GazeSamples, ConfiguringLaterBackfillsEarlierSamples) {
  GazeSamples s;
  s.Configure(Eye::kLeft, field::kPlane);
  s.Append(Sample(0, 1));
  s.Configure(Eye::kRight, field::kPlane);  // a later block records the right eye too
  GazeSample b = Sample(10, 2);
  b.eye(Eye::kRight).plane = Vec2f(7, 8);
  s.Append(b);
  EXPECT_EQ(s[0].eye(Eye::kRight).status, SampleStatus::kNotRecorded);
  EXPECT_TRUE(std::isnan(s[0].eye(Eye::kRight).plane.x));
  EXPECT_EQ(s[1].eye(Eye::kRight).plane.x, 7.0f);
}

TEST(GazeSamples, SelectPermutesAndSubsetsEveryColumn) {
  GazeSamples s;
  s.Configure(Eye::kLeft, field::kPlane);
  s.ConfigureExtras(false, true);
  for (int i = 0; i < 5; ++i) {
    GazeSample g = Sample(i, static_cast<float>(i));
    g.confidence = 0.1f * static_cast<float>(i);
    s.Append(g);
  }
  s.SetStatus(3, Eye::kLeft, SampleStatus::kBlink);
  s.Select({4, 3, 0});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.time(), (std::vector<Timestamp>{4, 3, 0}));
  EXPECT_EQ(s[1].eye(Eye::kLeft).status, SampleStatus::kBlink);
  EXPECT_EQ(s[1].eye(Eye::kLeft).plane.x, 3.0f);
  EXPECT_FLOAT_EQ(s[0].confidence, 0.4f);
  EXPECT_EQ(s.bytes() >= 3 * (sizeof(Timestamp) + 1 + sizeof(Vec2f) + sizeof(float)), true);
}

}  // namespace
}  // namespace regard

namespace regard {
namespace {

TEST(TimeIndex, FindsSamplesInAnIntervalSortedOrNot) {
  const std::vector<Timestamp> sorted = {0, 10, 20, 30, 40};
  std::vector<std::size_t> hits;
  TimeIndex(sorted).ForEachIn(10, 30, [&](std::size_t i) { hits.push_back(i); });
  EXPECT_EQ(hits, (std::vector<std::size_t>{1, 2, 3}));
  const std::vector<Timestamp> shuffled = {30, 0, 20, 40, 10};  // a file whose time steps back
  hits.clear();
  TimeIndex(shuffled).ForEachIn(10, 30, [&](std::size_t i) { hits.push_back(i); });
  EXPECT_EQ(hits, (std::vector<std::size_t>{4, 2, 0}));  // in time order
  hits.clear();
  TimeIndex(shuffled).ForEachIn(41, 50, [&](std::size_t i) { hits.push_back(i); });
  EXPECT_TRUE(hits.empty());
}

}  // namespace
}  // namespace regard
