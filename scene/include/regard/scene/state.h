// The scene as it was at a time t: every node's world transform and morph weights, from the glTF
// animations and from tracked poses of nodes (objects picked up and moved during a study, tracked
// real objects), so that each viewing event is evaluated against the scene of its own instant.
#pragma once

#include <vector>

#include "regard/core/time.h"
#include "regard/scene/scene.h"

namespace regard::scene {

// Poses of one node over time, on the recording's clock. A pose is world_from_node: it replaces the
// node's place in the world (its parents are ignored while it is tracked); its children follow.
// Between samples the pose is interpolated (linear translation, slerp rotation); before the first
// and after the last sample the nearest one holds.
struct PoseTrack {
  int node = -1;
  std::vector<Timestamp> time;  // increasing
  std::vector<Rigid3d> world_from_node;
};

// How the scene moves: the glTF animations, all started at `animation_start` on the recording's
// clock (optionally looping), and the tracked nodes.
struct Motion {
  Timestamp animation_start = 0;
  bool loop = false;
  std::vector<PoseTrack> tracks;
};

struct SceneState {
  std::vector<Mat4d> world_from_node;             // one per node
  std::vector<std::vector<float>> morph_weights;  // one per node; empty where its mesh has no targets
};

// The rest pose (no animation, no tracks).
SceneState RestState(const Scene& scene);
// The scene at time t. `state` is reused between calls (no allocation once sized).
void Evaluate(const Scene& scene, const Motion& motion, Timestamp t, SceneState* state);

// Whether a node's geometry changes shape (a skin or morph targets), not only its transform.
bool IsDeformable(const Scene& scene, int node);
// A node's mesh positions in the world frame for the state: skinned (the node's own transform is
// then ignored, as glTF says), morphed, or rigidly transformed.
void WorldPositions(const Scene& scene, const SceneState& state, int node, std::vector<Vec3f>* out);

}  // namespace regard::scene
