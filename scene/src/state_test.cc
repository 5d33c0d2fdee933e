#include "regard/scene/state.h"

#include <gtest/gtest.h>

namespace regard::scene {
namespace {

// A parent at (1, 0, 0) with a child 2 m in front of it (-Z); the parent turns 90° about +Y over
// 2 s (linear key times 0 and 2 s).
Scene Arm() {
  Scene s;
  s.nodes.resize(2);
  s.nodes[0].name = "parent";
  s.nodes[0].translation = {1, 0, 0};
  s.nodes[0].children = {1};
  s.nodes[1].name = "child";
  s.nodes[1].parent = 0;
  s.nodes[1].translation = {0, 0, -2};
  s.roots = {0};
  Animation a;
  Channel c;
  c.node = 0;
  c.path = AnimatedPath::kRotation;
  c.components = 4;
  c.times = {0, 2};
  const Quatd q = glm::angleAxis(DegToRad(90), Vec3d(0, 1, 0));
  c.values = {0, 0, 0, 1, 0, static_cast<float>(q.y), 0, static_cast<float>(q.w)};
  a.channels.push_back(c);
  a.duration_s = 2;
  s.animations.push_back(a);
  return s;
}

Vec3d Origin(const SceneState& st, int node) { return Vec3d(st.world_from_node[node][3]); }

TEST(Evaluate, AnimatedParentCarriesItsChild) {
  Scene s = Arm();
  Motion m;
  m.animation_start = FromSeconds(10);
  SceneState st;
  Evaluate(s, m, FromSeconds(10), &st);
  EXPECT_NEAR(glm::distance(Origin(st, 1), Vec3d(1, 0, -2)), 0, 1e-9);
  // Half-way: 45° about +Y turns -Z toward -X: (1 - 2 sin 45°, 0, -2 cos 45°).
  Evaluate(s, m, FromSeconds(11), &st);
  const double h = 2 * std::sqrt(0.5);
  EXPECT_NEAR(glm::distance(Origin(st, 1), Vec3d(1 - h, 0, -h)), 0, 1e-6);
  // After the last key the last value holds; with loop the animation starts again.
  Evaluate(s, m, FromSeconds(15), &st);
  EXPECT_NEAR(glm::distance(Origin(st, 1), Vec3d(-1, 0, 0)), 0, 1e-6);
  m.loop = true;
  Evaluate(s, m, FromSeconds(13), &st);  // 3 s = 1 s into the second loop
  EXPECT_NEAR(glm::distance(Origin(st, 1), Vec3d(1 - h, 0, -h)), 0, 1e-6);
}

TEST(Evaluate, StepAndCubicSplineKeys) {
  Scene s;
  s.nodes.resize(1);
  s.roots = {0};
  Animation a;
  Channel c;
  c.node = 0;
  c.path = AnimatedPath::kTranslation;
  c.interpolation = Interpolation::kStep;
  c.times = {0, 1};
  c.values = {0, 0, 0, 4, 0, 0};
  a.channels.push_back(c);
  s.animations.push_back(a);
  SceneState st;
  Evaluate(s, Motion{}, FromSeconds(0.9), &st);
  EXPECT_DOUBLE_EQ(Origin(st, 0).x, 0.0);
  Evaluate(s, Motion{}, FromSeconds(1.0), &st);
  EXPECT_DOUBLE_EQ(Origin(st, 0).x, 4.0);
  // Cubic spline with zero tangents from 0 to 4 over 1 s: smoothstep, 0.5 at the middle → 2.
  Channel& cs = s.animations[0].channels[0];
  cs.interpolation = Interpolation::kCubicSpline;
  cs.values = {0, 0, 0, 0, 0, 0, 0, 0, 0, /* key 1 */ 0, 0, 0, 4, 0, 0, 0, 0, 0};
  Evaluate(s, Motion{}, FromSeconds(0.5), &st);
  EXPECT_NEAR(Origin(st, 0).x, 2.0, 1e-6);
  Evaluate(s, Motion{}, FromSeconds(0.25), &st);
  EXPECT_NEAR(Origin(st, 0).x, 4.0 * (3 * 0.0625 - 2 * 0.015625), 1e-6);  // 4·(3f² − 2f³)
}

TEST(Evaluate, TrackedPoseReplacesTheNodesPlaceAndIsInterpolated) {
  Scene s = Arm();
  s.animations.clear();
  Motion m;
  PoseTrack track;
  track.node = 0;  // the parent is picked up and carried from x = 0 to x = 2 over 1 s
  track.time = {FromSeconds(5), FromSeconds(6)};
  track.world_from_node = {Rigid3d{Quatd(1, 0, 0, 0), Vec3d(0, 1, 0)},
                           Rigid3d{Quatd(1, 0, 0, 0), Vec3d(2, 1, 0)}};
  m.tracks.push_back(track);
  SceneState st;
  Evaluate(s, m, FromSeconds(5.25), &st);
  EXPECT_NEAR(glm::distance(Origin(st, 0), Vec3d(0.5, 1, 0)), 0, 1e-9);
  EXPECT_NEAR(glm::distance(Origin(st, 1), Vec3d(0.5, 1, -2)), 0, 1e-9);  // the child follows
  Evaluate(s, m, FromSeconds(1), &st);                                    // before the track: its first pose
  EXPECT_NEAR(glm::distance(Origin(st, 0), Vec3d(0, 1, 0)), 0, 1e-9);
}

TEST(WorldPositions, MorphWeightsAndSkinsMoveVertices) {
  Scene s;
  s.nodes.resize(3);
  s.roots = {0, 1};
  Mesh mesh;
  mesh.positions = {{0, 0, 0}, {1, 0, 0}};
  mesh.morph_deltas = {{{0, 1, 0}, {0, 1, 0}}};
  mesh.morph_weights = {0.25f};
  s.meshes.push_back(mesh);
  s.nodes[0].mesh = 0;
  s.nodes[0].translation = {0, 0, -1};
  EXPECT_TRUE(IsDeformable(s, 0));
  std::vector<Vec3f> p;
  SceneState st = RestState(s);
  WorldPositions(s, st, 0, &p);
  EXPECT_EQ(p[1], Vec3f(1, 0.25f, -1));
  // A skin of one joint (node 1) at (0, 2, 0) with an identity inverse bind: every vertex moves
  // with the joint; the mesh node's own transform is ignored.
  s.meshes[0].morph_deltas.clear();
  s.meshes[0].morph_weights.clear();
  s.meshes[0].joints = {glm::u16vec4(0), glm::u16vec4(0)};
  s.meshes[0].weights = {Vec4f(1, 0, 0, 0), Vec4f(1, 0, 0, 0)};
  s.skins.push_back(Skin{"s", {1}, {Mat4d(1.0)}});
  s.nodes[0].skin = 0;
  s.nodes[1].translation = {0, 2, 0};
  st = RestState(s);
  WorldPositions(s, st, 0, &p);
  EXPECT_EQ(p[1], Vec3f(1, 2, 0));
}

}  // namespace
}  // namespace regard::scene
