#include "regard/gaze/por.h"

#include <gtest/gtest.h>

#include "regard/scene/shapes.h"

namespace regard::gaze {
namespace {

// A lattice (a fence pane, first) at 1 m and a poster behind it at 3 m, both straight ahead.
scene::Scene FenceAndPoster() {
  scene::Scene s;
  s.meshes = {scene::Rectangle(2, 2), scene::Rectangle(2, 2)};
  for (int i = 0; i < 2; ++i) {
    scene::Node n;
    n.name = i == 0 ? "fence" : "poster";
    n.mesh = i;
    n.translation = {0, 1.6, i == 0 ? -1.0 : -3.0};
    s.nodes.push_back(n);
    s.roots.push_back(i);
  }
  return s;
}

// A fixation at head pose (0, 1.6, 0) looking straight ahead, eyes converging at `depth`.
ViewingEvent LookAt(double depth) {
  ViewingEvent e;
  e.world_from_head = Rigid3d{Quatd(1, 0, 0, 0), Vec3d(0, 1.6, 0)};
  const Vec3d target(0.1, 0.05, -depth);
  e.eye_origin = {Vec3d(-0.0315, 0, 0), Vec3d(0.0315, 0, 0)};
  e.eye_direction = {glm::normalize(target - e.eye_origin[0]), glm::normalize(target - e.eye_origin[1])};
  e.direction = glm::normalize(target);
  e.duration = FromMilliseconds(200);
  return e;
}

TEST(LocateEvents, RaycastTakesTheFirstSurfaceHybridTheOneTheEyesConvergedOn) {
  scene::Scene s = FenceAndPoster();
  auto rc = scene::RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  SceneView view{&s, nullptr, &*rc, {}};
  std::vector<ViewingEvent> events = {LookAt(3.0)};
  PorOptions o;
  PorSummary sum = LocateEvents(&events, &view, o);
  EXPECT_EQ(sum.located, 1u);
  EXPECT_EQ(events[0].object, "fence");
  EXPECT_EQ(events[0].por_status, PorStatus::kRaycast);
  EXPECT_NEAR(events[0].point_of_regard->z, -1.0, 1e-5);
  // The cyclopean ray passes (0.1, 0.05) at 3 m, so (0.0333, 0.0167) at 1 m: uv = 0.5 + x / 2.
  EXPECT_NEAR(events[0].uv.x, 0.5 + 0.1 / 3 / 2, 1e-5);
  EXPECT_NEAR(events[0].uv.y, 0.5 + 0.05 / 3 / 2, 1e-5);
  o.method = PorMethod::kHybrid;
  LocateEvents(&events, &view, o);
  EXPECT_EQ(events[0].object, "poster");
  EXPECT_EQ(events[0].por_status, PorStatus::kHybrid);
  EXPECT_NEAR(events[0].point_of_regard->z, -3.0, 1e-4);
  EXPECT_NEAR(events[0].local_point.x, 0.1, 1e-4);
  EXPECT_GT(events[0].depth_sigma_m, 0);
  // Converging on the fence: hybrid keeps the fence.
  events = {LookAt(1.0)};
  LocateEvents(&events, &view, o);
  EXPECT_EQ(events[0].object, "fence");
}

TEST(LocateEvents, VergenceNeedsNoSceneAndMissingHeadPosesAreNamed) {
  std::vector<ViewingEvent> events = {LookAt(2.0), LookAt(2.0)};
  events[1].world_from_head.reset();
  events.push_back(ViewingEvent{});
  events.back().type = EventKind::kSaccade;
  PorOptions o;
  o.method = PorMethod::kVergence;
  PorSummary sum = LocateEvents(&events, nullptr, o);
  EXPECT_EQ(sum.events, 2u);  // the saccade is not located
  EXPECT_EQ(sum.located, 1u);
  EXPECT_EQ(sum.no_head_pose, 1u);
  EXPECT_NEAR(glm::distance(*events[0].point_of_regard, Vec3d(0.1, 1.65, -2.0)), 0, 1e-9);
  EXPECT_TRUE(events[0].object.empty());
  EXPECT_EQ(events[1].por_status, PorStatus::kNoHeadPose);
  EXPECT_FALSE(events[1].point_of_regard);
}

TEST(LocateEvents, MovingObjectsAreEvaluatedAtEachEventsTime) {
  scene::Scene s = FenceAndPoster();
  s.nodes[0].translation = {5, 1.6, -1};  // the fence out of the way
  auto rc = scene::RayCaster::Create(s);
  ASSERT_TRUE(rc.ok());
  // The poster is carried 3 m to the right between t = 1 s and t = 2 s.
  scene::Motion motion;
  motion.tracks.push_back(scene::PoseTrack{
      1,
      {FromSeconds(1), FromSeconds(2)},
      {Rigid3d{Quatd(1, 0, 0, 0), Vec3d(0, 1.6, -3)}, Rigid3d{Quatd(1, 0, 0, 0), Vec3d(3, 1.6, -3)}}});
  SceneView view{&s, &motion, &*rc, {}};
  std::vector<ViewingEvent> events = {LookAt(3.0), LookAt(3.0)};
  events[0].start = FromSeconds(0.5);
  events[1].start = FromSeconds(2.5);
  LocateEvents(&events, &view, PorOptions{});
  EXPECT_EQ(events[0].object, "poster");
  EXPECT_EQ(events[1].por_status, PorStatus::kNoHit);
}

TEST(RayEye, NamesReadBackAndOthersAreRefused) {
  for (RayEye e : {RayEye::kCyclopean, RayEye::kLeft, RayEye::kRight}) {
    RayEye back = e == RayEye::kLeft ? RayEye::kRight : RayEye::kLeft;
    EXPECT_TRUE(ParseRayEye(ToString(e), &back));
    EXPECT_EQ(back, e);
  }
  RayEye eye = RayEye::kLeft;
  EXPECT_FALSE(ParseRayEye("centre", &eye));
  EXPECT_EQ(eye, RayEye::kLeft);
  EXPECT_STREQ(ToString(RayEye::kCyclopean), "cyclopean");
}

}  // namespace
}  // namespace regard::gaze
