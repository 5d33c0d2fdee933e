// The reference baker, on the CPU's cores (bake.h says what a bake computes; MakeBaker picks this
// one or the OpenGL one). Each event's texels are found through the texel surfaces' tiles and
// blocks near its point of regard; the steps of one event are in cpu_baker.cc, in the order of
// the algorithm: the event into each node's frame within reach, tiles and blocks within the cut,
// the Gaussian's weights, the texels an eye sees, the add.
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "regard/heatmap/bake.h"

namespace regard::heatmap {

namespace internal {
struct TexelSurface;
}

class CpuBaker : public Baker {
 public:
  // The scene, its targets and ray caster must outlive the baker; motion may be null (a static scene).
  static Result<CpuBaker> Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                 scene::RayCaster* caster, const scene::Motion* motion,
                                 const BakeOptions& options);
  // Bakes the events into `out` (created empty on first use).
  BakeStats Bake(const std::vector<ViewingEvent>& events, AttentionSet* out) override;

  // The texels of target `i`'s texture that its UV charts cover (1) or that lie in gutters (0),
  // resolution², row-major: the mask for seam dilation.
  std::vector<std::uint8_t> Coverage(std::size_t i) const override;
  std::string backend() const override { return "cpu"; }
  std::vector<std::string> warnings() const override;

  // Memory held by the texel surfaces (shared by meshes with the same triangles and UVs).
  std::size_t surface_bytes() const;
  // The memory of target i's texel surface alone (what it would hold with a mesh of its own).
  std::size_t surface_bytes(std::size_t i) const;

 private:
  CpuBaker() = default;
  BakeStats BakeRun(const ViewingEvent* const* events, std::size_t n, scene::RayCaster* caster,
                    AttentionSet* out) const;
  const scene::Scene* scene_ = nullptr;
  const scene::TargetSet* targets_ = nullptr;
  scene::RayCaster* caster_ = nullptr;
  const scene::Motion* motion_ = nullptr;
  BakeOptions options_;
  std::vector<std::shared_ptr<const internal::TexelSurface>>
      surfaces_;                                  // per mesh index, for meshes of targets
  std::vector<std::pair<Vec3d, double>> bounds_;  // per mesh: local bounding sphere
};

}  // namespace regard::heatmap
