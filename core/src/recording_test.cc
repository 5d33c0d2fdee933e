#include "regard/core/recording.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "regard/core/viewing_event.h"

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

TEST(PorStatus, EveryStatusReadsBackFromItsOwnNameAndNoOtherNameReads) {
  std::vector<std::string> names;
  for (int k = 0; k <= static_cast<int>(PorStatus::kTooFar); ++k) {
    const auto s = static_cast<PorStatus>(k);
    const std::string name = ToString(s);
    EXPECT_NE(name, "?") << k;
    PorStatus back = PorStatus::kTooFar;
    ASSERT_TRUE(ParsePorStatus(name, &back)) << name;
    EXPECT_EQ(back, s) << name;
    EXPECT_EQ(std::find(names.begin(), names.end(), name), names.end()) << name << " twice";
    names.push_back(name);
  }
  EXPECT_EQ(ToString(PorStatus::kNone), std::string());
  EXPECT_EQ(ToString(PorStatus::kBackFace), std::string("back face"));
  PorStatus out = PorStatus::kNone;
  EXPECT_FALSE(ParsePorStatus("Raycast", &out));
  EXPECT_FALSE(ParsePorStatus("ok", &out));
  EXPECT_EQ(PorStatusNames().substr(0, 23), "raycast, hybrid, vergen");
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
