#include "regard/core/recording.h"

#include <gtest/gtest.h>

namespace regard {
namespace {

// The Andersson et al. (2017) screen: 0.38 x 0.30 m, 1024 x 768 px, at 0.67 m.
const ScreenGeometry kScreen{0.38, 0.30, 1024, 768, 0.67};

TEST(ScreenPixelToDirection, CentreIsStraightAheadAlongMinusZ) {
  Vec3f d = ScreenPixelToDirection(kScreen, Vec2f(512, 384));
  EXPECT_NEAR(d.x, 0.0f, 1e-7f);
  EXPECT_NEAR(d.y, 0.0f, 1e-7f);
  EXPECT_NEAR(d.z, -1.0f, 1e-7f);
}

TEST(ScreenPixelToDirection, EdgesMatchTheBenchmarkGeometry) {
  // Right edge: atan(0.19 / 0.67) = 15.832°; top edge: atan(0.15 / 0.67) = 12.619°, upward (+Y).
  Vec3f right = ScreenPixelToDirection(kScreen, Vec2f(1024, 384));
  EXPECT_NEAR(RadToDeg(std::atan2(right.x, -right.z)), RadToDeg(std::atan(0.19 / 0.67)), 1e-4);
  Vec3f top = ScreenPixelToDirection(kScreen, Vec2f(512, 0));
  EXPECT_GT(top.y, 0.0f);
  EXPECT_NEAR(RadToDeg(std::atan2(top.y, -top.z)), RadToDeg(std::atan(0.15 / 0.67)), 1e-4);
}

TEST(EyeSample, DefaultsToNotRecordedWithNaNValues) {
  GazeSample s;
  for (const EyeSample& e : s.eyes) {
    EXPECT_FALSE(e.valid());
    EXPECT_EQ(e.status, SampleStatus::kNotRecorded);
    EXPECT_TRUE(std::isnan(e.direction.x));
  }
  s.eye(Eye::kRight).status = SampleStatus::kValid;
  EXPECT_TRUE(s.eyes[1].valid());
  EXPECT_STREQ(ToString(SampleStatus::kLowConfidence), "low confidence");
}

}  // namespace
}  // namespace regard
