#include "regard/core/geometry.h"

#include <gtest/gtest.h>

namespace regard {
namespace {

TEST(AngleBetween, ClosedFormAnglesIncludingTinyAndOpposite) {
  EXPECT_NEAR(AngleBetween(Vec3d(1, 0, 0), Vec3d(0, 1, 0)), kPi / 2, 1e-15);
  EXPECT_NEAR(AngleBetween(Vec3d(1, 0, 0), Vec3d(-1, 0, 0)), kPi, 1e-15);
  // 1e-8 rad apart: acos(dot) would round to 0 here.
  EXPECT_NEAR(AngleBetween(Vec3d(1, 0, 0), Vec3d(std::cos(1e-8), std::sin(1e-8), 0)), 1e-8, 1e-20);
  EXPECT_NEAR(AngleBetween(Vec3d(2, 0, 0), Vec3d(3, 3, 0)), kPi / 4, 1e-15);  // lengths ignored
  EXPECT_TRUE(std::isnan(AngleBetween(Vec3d(0), Vec3d(1, 0, 0))));
}

TEST(Rigid3d, ComposeAndInverseFollowTargetFromSourceNaming) {
  // head_from_eye: eye 3 cm to the right; world_from_head: turned 90° about +Y, 1.7 m up.
  Rigid3d head_from_eye{Quatd(1, 0, 0, 0), Vec3d(0.03, 0, 0)};
  Rigid3d world_from_head{glm::angleAxis(kPi / 2, Vec3d(0, 1, 0)), Vec3d(0, 1.7, 0)};
  Rigid3d world_from_eye = world_from_head * head_from_eye;
  Vec3d eye_in_world = world_from_eye * Vec3d(0);
  // +X rotated by +90° about +Y is -Z.
  EXPECT_NEAR(eye_in_world.x, 0.0, 1e-15);
  EXPECT_NEAR(eye_in_world.y, 1.7, 1e-15);
  EXPECT_NEAR(eye_in_world.z, -0.03, 1e-15);
  Vec3d back = world_from_eye.Inverse() * eye_in_world;
  EXPECT_NEAR(glm::length(back), 0.0, 1e-15);
}

TEST(Rigid3d, InterpolateHalfwayHalvesAngleAndTranslation) {
  Rigid3d a;
  Rigid3d b{glm::angleAxis(DegToRad(40), Vec3d(0, 0, 1)), Vec3d(2, 0, 0)};
  Rigid3d m = Interpolate(a, b, 0.5);
  EXPECT_NEAR(RadToDeg(glm::angle(m.rotation)), 20.0, 1e-12);
  EXPECT_NEAR(m.translation.x, 1.0, 1e-15);
}

}  // namespace
}  // namespace regard
