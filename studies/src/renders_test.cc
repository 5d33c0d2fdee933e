// The reviewer renders' cameras: the summary's pages share one scene view chosen from everyone's
// attention; a participant's page (its own report stage) frames that participant's own.
#include "renders.h"

#include <gtest/gtest.h>

#include "regard/heatmap/cpu_baker.h"
#include "regard/scene/raycast.h"
#include "regard/scene/shapes.h"

namespace regard::studies::internal {
namespace {

// A look of `seconds` at world point p from the origin.
ViewingEvent Look(const Vec3d& p, double seconds) {
  ViewingEvent e;
  e.world_from_head = Rigid3d{};
  e.eye_origin = {Vec3d(-0.0315, 0, 0), Vec3d(0.0315, 0, 0)};
  e.point_of_regard = p;
  e.duration = FromSeconds(seconds);
  return e;
}

TEST(Renders, AParticipantsSceneViewFramesItsOwnAttentionTheSummarysEveryones) {
  scene::Scene s;
  scene::AddNode(&s, scene::Rectangle(1, 1), "left", Vec3d(-2, 0, -3));  // both face +z
  scene::AddNode(&s, scene::Rectangle(1, 1), "right", Vec3d(2, 0, -3));
  scene::TargetOptions to;
  to.patterns = {"left", "right"};
  auto targets = scene::SelectTargets(s, to);
  ASSERT_TRUE(targets.ok());
  auto caster = scene::RayCaster::Create(s);
  ASSERT_TRUE(caster.ok());
  heatmap::BakeOptions bo;
  bo.resolution = 128;
  auto baker = heatmap::CpuBaker::Create(s, *targets, &*caster, nullptr, bo);
  ASSERT_TRUE(baker.ok());
  heatmap::AttentionSet own, everyone;
  baker->Bake({Look(Vec3d(-2, 0, -3), 0.5)}, &own);  // one participant, on the left only
  baker->Bake({Look(Vec3d(-2, 0, -3), 0.5), Look(Vec3d(2, 0, -3), 0.5)}, &everyone);
  std::vector<std::vector<std::uint8_t>> coverage;
  for (std::size_t t = 0; t < 2; ++t) coverage.push_back(baker->Coverage(t));
  Study study;
  study.render_targets = 1;

  Renders alone(study, s, *targets, coverage, nullptr);
  if (!alone.why().empty()) GTEST_SKIP() << "no reviewer renders here: " << alone.why();
  const std::vector<heatmap::Camera> mine = alone.CamerasFor(own);
  ASSERT_EQ(mine.size(), 2u);  // the scene view, then the one close-up
  EXPECT_EQ(mine[0].name, "scene");
  EXPECT_NEAR(mine[0].look_at.x, -2.0, 0.05);  // the participant's own spot
  EXPECT_EQ(mine[1].name, "left");

  Renders shared(study, s, *targets, coverage, &everyone);
  const std::vector<heatmap::Camera> page = shared.CamerasFor(own);
  ASSERT_EQ(page.size(), 2u);
  EXPECT_EQ(page[0].name, "scene");
  EXPECT_NEAR(page[0].look_at.x, 0.0, 0.05);  // between everyone's two spots
  EXPECT_GT(glm::distance(page[0].eye, page[0].look_at), glm::distance(mine[0].eye, mine[0].look_at));
  EXPECT_EQ(page[1].name, "left");
  EXPECT_NEAR(page[1].look_at.x, -2.0, 0.05);  // the close-up is still the page's own
}

}  // namespace
}  // namespace regard::studies::internal
