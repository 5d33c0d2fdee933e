// Baking viewing events into Attention Textures on the CPU — the reference baker.
//
// For each event with a point of regard p: the scene as it was at the event's middle; for each
// target node near p, every texel whose surface point x lies within k·σ of p (a grid over the
// target's texel points in its own frame finds them) gets d · exp(−|x − p|²/(2σ²)), if x faces at
// least one eye and that eye sees it (no surface between eye and x: `exact` visibility, a ray per
// eye and texel, with Embree). Texel points are fixed in the target's own frame, so attention stays
// on the surface of an object that moves.
#pragma once

#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/core/viewing_event.h"
#include "regard/heatmap/attention.h"
#include "regard/heatmap/texture.h"
#include "regard/scene/raycast.h"
#include "regard/scene/state.h"
#include "regard/scene/targets.h"

namespace regard::heatmap {

enum class Visibility : std::uint8_t {
  kExact,  // a ray from each eye to each texel point
  kNone,   // no occlusion test (for comparison: what a baker without occlusion paints)
};

struct BakeOptions {
  AttentionModel model;
  Visibility visibility = Visibility::kExact;
  // Texels per side of every target's texture; 0: chosen per target from its surface area so that a
  // texel is at most σ/2 for a look from `near_m` away (σ = near_m · tan θ), as a power of two in
  // [16, max_resolution] — a scene is modelled no finer than its nearest look can resolve.
  int resolution = 512;
  double near_m = 0.5;
  int max_resolution = 2048;
  int uv_set = 0;
  std::string Check() const;
};

// The surface points behind a target mesh's texels, in the mesh's own frame.
struct TexelSurface {
  int resolution = 0;
  std::vector<std::int32_t> texel;  // y · resolution + x, one per point
  std::vector<Vec3f> point;         // the texel centre's surface point (mesh frame, metres)
  std::vector<Vec3f> normal;        // the triangle's unit normal there (mesh frame; counter-clockwise front)
  // A uniform grid over the points: cell (i, j, k) holds points[cell_start[c] .. cell_start[c + 1]).
  Vec3d grid_origin{0.0};
  double cell = 1.0;
  int nx = 1, ny = 1, nz = 1;
  std::vector<std::int32_t> cell_start, order;

  // Calls f(index) for each point within `radius` of `centre` (mesh frame).
  template <typename F>
  void ForEachNear(const Vec3d& centre, double radius, F f) const;
};

// The automatic resolution (BakeOptions::resolution = 0) of a mesh: √(area / UV share) / (σ/2) with
// σ = near_m · tan θ, rounded up to a power of two and clamped to [16, max_resolution].
int AutoResolution(const scene::Mesh& mesh, const BakeOptions& options);

// Every texel centre covered by the mesh's UV set; where UVs overlap, the first triangle wins.
TexelSurface BuildTexelSurface(const scene::Mesh& mesh, int resolution, int uv_set = 0);

struct BakeStats {
  std::size_t events = 0, baked = 0;  // events considered, events that painted at least one texel
  std::size_t texel_updates = 0, visibility_rays = 0;
};

// One texture per target (in the order of targets.targets).
struct AttentionSet {
  std::vector<std::string> names;
  std::vector<AttentionTexture> textures;
  AttentionSet& operator+=(const AttentionSet& other);  // same targets, same resolutions
};

class CpuBaker {
 public:
  // The scene, its targets and ray caster must outlive the baker; motion may be null (a static scene).
  static Result<CpuBaker> Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                 scene::RayCaster* caster, const scene::Motion* motion,
                                 const BakeOptions& options);
  // Bakes the events into `out` (created empty on first use).
  BakeStats Bake(const std::vector<ViewingEvent>& events, AttentionSet* out);

 private:
  CpuBaker() = default;
  const scene::Scene* scene_ = nullptr;
  const scene::TargetSet* targets_ = nullptr;
  scene::RayCaster* caster_ = nullptr;
  const scene::Motion* motion_ = nullptr;
  BakeOptions options_;
  std::vector<TexelSurface> surfaces_;            // per mesh index, built for meshes of targets
  std::vector<std::pair<Vec3d, double>> bounds_;  // per mesh: local bounding sphere
};

template <typename F>
void TexelSurface::ForEachNear(const Vec3d& c, double r, F f) const {
  if (point.empty()) return;
  auto clampi = [](double v, int n) { return std::max(0, std::min(n - 1, static_cast<int>(std::floor(v)))); };
  const Vec3d lo = (c - Vec3d(r) - grid_origin) / cell, hi = (c + Vec3d(r) - grid_origin) / cell;
  if (hi.x < 0 || hi.y < 0 || hi.z < 0 || lo.x >= nx || lo.y >= ny || lo.z >= nz) return;
  const int x0 = clampi(lo.x, nx), x1 = clampi(hi.x, nx), y0 = clampi(lo.y, ny), y1 = clampi(hi.y, ny);
  const int z0 = clampi(lo.z, nz), z1 = clampi(hi.z, nz);
  const double r2 = r * r;
  for (int k = z0; k <= z1; ++k)
    for (int j = y0; j <= y1; ++j)
      for (int i = x0; i <= x1; ++i) {
        const std::size_t cidx = (static_cast<std::size_t>(k) * ny + j) * nx + i;
        for (std::int32_t o = cell_start[cidx]; o < cell_start[cidx + 1]; ++o) {
          const std::int32_t p = order[static_cast<std::size_t>(o)];
          const Vec3d d = Vec3d(point[static_cast<std::size_t>(p)]) - c;
          if (glm::dot(d, d) <= r2) f(p);
        }
      }
}

}  // namespace regard::heatmap
