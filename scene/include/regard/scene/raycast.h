// Ray casting into a scene with Embree 3: the closest hit with its node, triangle, barycentric
// coordinates, texture coordinates and the point in the node's own frame.
//
// Rigid nodes are Embree instances of one acceleration structure per mesh, so a new pose costs a
// transform update of the top level, not a rebuild; nodes that change shape (skins, morph targets)
// hold world-space triangles that Update() refits. The RayCaster keeps a reference to the Scene,
// which must outlive it. Cast() may run from several threads at once; Update() may not.
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/status.h"
#include "regard/scene/scene.h"
#include "regard/scene/state.h"

namespace regard::scene {

struct Ray {
  Vec3d origin{0.0};     // world, metres
  Vec3d direction{0.0};  // world, unit length
};

struct Hit {
  int node = -1;               // the node hit; -1: nothing
  std::uint32_t triangle = 0;  // index into the node's mesh's triangles
  Vec2f barycentric{0.0f};     // (u, v): the point is (1-u-v)·v0 + u·v1 + v·v2
  double distance = std::numeric_limits<double>::infinity();  // along the ray, metres
  Vec3d point{kNaN};                                          // world
  Vec3d local_point{kNaN};                                    // in the mesh's frame (rest shape), metres
  Vec2f uv{kNaN2f};      // TEXCOORD_0 at the point; NaN where the mesh has none
  double angle_deg = 0;  // cone casts: angle between the gaze ray and the ray that hit
  // The ray met the triangle from behind (its counter-clockwise front, in the world, faces away):
  // the eye is inside a closed object, or looks at a surface that was modelled one-sided.
  bool back_face = false;

  bool hit() const { return node >= 0; }
};

// The angular tolerance mode: a ray that misses every accepted object within `tolerance_deg` is
// assigned to the accepted object, visible within the cone, at the smallest angle from it; among
// equal angles the nearest. The cone is sampled in rings `step_deg` apart (a ray every `step_deg`
// of arc along each ring), innermost first, and stops at the first ring that finds one.
struct ConeOptions {
  double tolerance_deg = 1.0;
  double step_deg = 0.1;
  std::string Check() const;
};

class RayCaster {
 public:
  // Builds the acceleration structures for the scene at rest; call Update() for another state.
  static Result<RayCaster> Create(const Scene& scene);
  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  ~RayCaster();

  void Update(const SceneState& state);

  // The closest hit within max_distance (metres).
  Hit Cast(const Ray& ray, double max_distance = std::numeric_limits<double>::infinity()) const;
  // Like Cast, but only hits on nodes with accept[node] set count (others still occlude); a miss
  // within `cone.tolerance_deg` looks for the nearest accepted object in angle. `accept` may be
  // empty (every node counts).
  Hit CastCone(const Ray& ray, const ConeOptions& cone, const std::vector<char>& accept,
               double max_distance = std::numeric_limits<double>::infinity()) const;

  // Whether any surface lies between `from` and `to` (world, metres), leaving out the last
  // `margin` metres before `to` (the surface that `to` lies on).
  bool Occluded(const Vec3d& from, const Vec3d& to, double margin = 1e-4) const;

  // A depth map: the distance from `origin` to the first surface along each of `n` directions (world,
  // unit length), or max_distance where none lies nearer. Cast 16 coherent rays at a time (fewer
  // than 10 left over: one at a time, which costs less than a packet that holds a few).
  void Distances(const Vec3d& origin, const Vec3f* directions, std::size_t n, double max_distance,
                 float* out) const;

  // Every hit along the ray, nearest first, up to max_hits (glass, fences, lattice windows: what
  // lies behind the first surface).
  std::vector<Hit> CastAll(const Ray& ray, std::size_t max_hits,
                           double max_distance = std::numeric_limits<double>::infinity()) const;

  std::size_t triangle_count() const;  // in the acceleration structures, over all instances

 private:
  struct Impl;
  explicit RayCaster(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace regard::scene
