// Which texels of a block an eye sees (internal to heatmap/: the CPU baker's visibility step).
// An event is put into each node's frame once (NodeEvent); a block's facing of each eye is settled
// from its cone of normals where it can be, its occlusion from the eye's depth map where the map
// allows (the whole-block test), and texel by texel otherwise.
#pragma once

#include <cstdint>

#include "block_kernel.h"
#include "depth_map.h"
#include "event_kernel.h"
#include "regard/heatmap/bake.h"
#include "regard/scene/raycast.h"
#include "texel_surface.h"

namespace regard::heatmap::internal {

enum class Facing : std::uint8_t { kAwayAll, kTowardAll, kMixed };

// Whether every texel of a block (or of a tile) faces the eye at `e` (the node's frame), or none
// does: with c, r its sphere, for a normal n within `spread` of the axis and a point x in the sphere,
// n·(e − x) ≥ n·(e − c) − r ≥ |e − c| cos(α + spread) − r, α the angle between axis and e − c;
// and at most |e − c| cos(α − spread) + r. `flip` turns the winding round for mirroring nodes.
// (With spread < π/2 and α ≤ π, cos(α + spread) > 0 means α + spread < π/2, and cos(α − spread) < 0
// means α − spread > π/2.)
// In terms of A = |e − c| cos α and B = |e − c| sin α ≥ 0, without divisions: toward all where
// A cos(spread) − r > B sin(spread), away from all where B sin(spread) < −(A cos(spread) + r); both
// sides squared where the left one is positive, so that B² = |e − c|² − A² needs no square root.
template <class Patch>
Facing FacingOf(const Patch& b, const Vec3f& e, float flip) {
  if (!(b.cos_spread > 0)) return Facing::kMixed;
  const Vec3f to_eye = e - b.centre;
  const float dist2 = glm::dot(to_eye, to_eye);
  if (!(dist2 > b.radius * b.radius)) return Facing::kMixed;
  const float A = flip * glm::dot(b.axis, to_eye);
  const float Bs2 = std::max(0.0f, dist2 - A * A) * (b.sin_spread * b.sin_spread);
  const float toward = A * b.cos_spread - b.radius, away = -(A * b.cos_spread + b.radius);
  if (toward > 0 && toward * toward > Bs2) return Facing::kTowardAll;
  if (away > 0 && away * away > Bs2) return Facing::kAwayAll;
  return Facing::kMixed;
}

// The event's depth maps, one per eye, cast when the first node within reach needs them. Where an
// eye lies too close to the point of regard for a map, the event falls back to exact rays.
struct EventSight {
  Visibility vis;
  bool maps_built = false;
  internal::DepthMap* maps;  // two

  void Prepare(const scene::RayCaster* caster, const internal::EventKernel& ek, const BakeOptions& o,
               BakeStats* stats) {
    if (vis != Visibility::kShadowMap || maps_built) return;
    maps_built = true;
    for (int j = 0; j < ek.n_eyes; ++j)
      if (!maps[j].Build(*caster, ek.eyes[j], ek.p, ek.reach, o.shadow_map_resolution, o.shadow_map_stride))
        vis = Visibility::kExact;
    if (vis == Visibility::kExact)
      ++stats->exact_fallbacks;
    else
      stats->shadow_maps += static_cast<std::size_t>(ek.n_eyes);
  }
  // The rays the maps took, counted once the event is done.
  void Finish(const internal::EventKernel& ek, BakeStats* stats) {
    if (maps_built)
      for (int j = 0; j < ek.n_eyes; ++j) stats->shadow_rays += maps[j].rays, maps[j].rays = 0;
  }
};

// One event as a node's frame sees it: the point of regard and the eyes in the node's own frame,
// the node's metric (|x − p|² in the world is Δᵀ G Δ for a local difference Δ), the support's
// radius there, and each eye's depth map as the node's frame reads it. With the visibility mode
// and what the exact test casts with, it is all a texel's test needs.
struct NodeEvent {
  const internal::EventKernel* ek = nullptr;
  const scene::Mat4d* world_from_node = nullptr;
  glm::dmat3 lin{1.0};  // the linear part of world_from_node
  Visibility vis = Visibility::kExact;
  scene::RayCaster* caster = nullptr;  // exact visibility's rays (world frame)
  Vec3d p{0.0};                        // the point of regard, node frame
  glm::dmat3 G{1.0};                   // linᵀ lin
  bool uniform = false;                // G a multiple of the identity (a node scaled evenly)
  double local_reach = 0;              // the support's radius in the node's frame (an upper bound)
  int n_eyes = 0;
  Vec3f eyes[2] = {Vec3f(0.0f), Vec3f(0.0f)};  // node frame
  float flip = 1;                              // −1 where the node mirrors (its winding turns round)
  struct EyeMap {
    internal::ShadowEye s;  // the eye in the node's frame, and its map frame (shadow maps only)
    float nb[9];            // normals into the map frame: B's inverse transpose, row-major
    internal::DepthMap* map = nullptr;
  } em[2];
};

// The event as node `world_from_node`'s frame sees it; the map frames only where `sight` casts
// shadow maps (prepared). `caster` casts exact visibility's rays.
NodeEvent InNodeFrame(const internal::EventKernel& ek, const scene::Mat4d& w, const EventSight& sight,
                      scene::RayCaster* caster);

// The Gaussian of the event in the node's frame (block_kernel.h).
internal::Gaussian GaussianOf(const NodeEvent& v, const AttentionModel& model);

// Whether nothing in the depth map lies in front of the block: every pixel ray through the image of
// the block's sphere reaches at least the nearer of the centre's depth and the block's own depth
// along that ray, less the sphere's diameter (the slack lets the block's own surface be met a little
// early). The block's own depth along a ray: where the ray meets the plane through the block's
// centre across its mean normal, for a block whose normals stay within 18° of it (a slanted block
// comes nearer than its centre on one side), from eight radii nearer than its centre (the rim of
// the image of a block slanted by 83°) to the sphere's far side.
// Then each texel of the block that faces the eye counts as seen (a front-facing patch this small
// cannot hide itself). e: the map frame from the node's frame (q = B x + C) and the map's scale,
// N the normals' map (B's inverse transpose, row-major). Blocks whose image spans more than 16 × 16
// pixels, or holds no pixel centre, are left to the per-texel test.
bool Unoccluded(internal::DepthMap& m, const internal::ShadowEye& e, const float* N,
                const TexelSurface::Block& b, internal::Isa isa);

// Whether texel slot i faces an eye that sees it: by that eye's depth map, by a ray from the eye
// (exact; counted in stats), or by facing alone (none).
__attribute__((always_inline)) inline bool SeenTexel(const NodeEvent& v, const TexelSurface& surf,
                                                     std::size_t i, BakeStats* stats) {
  const float x = surf.px[i], y = surf.py[i], z = surf.pz[i];
  for (int j = 0; j < v.n_eyes; ++j) {
    const internal::ShadowEye& m = v.em[j].s;
    if (v.vis == Visibility::kShadowMap) {
      float r, bias;
      const std::int32_t px =
          internal::ShadowPoint(m, x, y, z, surf.nx[i], surf.ny[i], surf.nz[i], &r, &bias);
      if (px >= 0 && !(r > v.em[j].map->AtPixel(px) + bias)) return true;
      continue;
    }
    const float facing = internal::FacingEye(m, x, y, z, surf.nx[i], surf.ny[i], surf.nz[i]);
    if (!(facing > 0)) continue;  // a back face for this eye
    if (v.vis == Visibility::kExact) {
      ++stats->visibility_rays;
      if (v.caster->Occluded(v.ek->eyes[j], Vec3d(*v.world_from_node * glm::dvec4(x, y, z, 1.0)))) continue;
    }
    return true;
  }
  return false;
}

// The texels among `inside` (bit q: slot block.first + q) of a block within the cut that face an
// eye that sees them, found with as few texel-by-texel tests as the block allows. `facing`: the
// block's facing of each eye (kMixed where not worked out; not kAwayAll for every eye).
//  - Without shadow maps (exact, none), or without block tests: exactly the texels SeenTexel
//    accepts; with visibility none, a block that faces an eye all over is settled whole.
//  - With shadow maps and block tests: an eye whose map shows nothing in front of the block
//    (Unoccluded) settles it whole where the block faces that eye all over, and, where it faces
//    that eye in part, makes its texels that face the eye seen without reading the map; the other
//    texels are those SeenTexel accepts (the second eye's map is read only for those the first
//    does not see).
// `*whole`: settled as a whole (the result is then `inside`).
std::uint64_t SeenTexels(const NodeEvent& v, const TexelSurface& surf, const TexelSurface::Block& block,
                         const Facing facing[2], std::uint64_t inside, bool block_tests, internal::Isa isa,
                         bool* whole, BakeStats* stats);

}  // namespace regard::heatmap::internal
