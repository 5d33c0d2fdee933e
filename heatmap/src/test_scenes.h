// What the bakers' tests share (internal to heatmap/'s tests): a look at a point, a scene with its
// targets and ray caster, and the relative L1 difference of two sets.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "regard/heatmap/bake.h"
#include "regard/heatmap/cpu_baker.h"

namespace regard::heatmap::test_scenes {

// A fixation of `seconds` at world point p, the eyes at the head origin ± 31.5 mm, head at identity.
inline ViewingEvent Look(const Vec3d& p, double seconds = 0.2, bool binocular = true) {
  ViewingEvent e;
  e.world_from_head = Rigid3d{};
  if (binocular) e.eye_origin = {Vec3d(-0.0315, 0, 0), Vec3d(0.0315, 0, 0)};
  e.point_of_regard = p;
  e.duration = FromSeconds(seconds);
  return e;
}

struct Bench {
  scene::Scene scene;
  scene::TargetSet targets;
  std::optional<scene::RayCaster> caster;
  void Finish(const std::vector<std::string>& target_names) {
    scene::TargetOptions o;
    o.patterns = target_names;
    targets = *scene::SelectTargets(scene, o);
    auto rc = scene::RayCaster::Create(scene);
    caster.emplace(std::move(*rc));
  }
};

// Per-texel relative L1 difference Σ|a − b| / Σ a over all targets.
inline double RelativeL1(const AttentionSet& a, const AttentionSet& b) {
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.textures.size(); ++i) {
    const std::vector<float> fa = a.textures[i].ToFloat(), fb = b.textures[i].ToFloat();
    for (std::size_t k = 0; k < fa.size(); ++k) num += std::abs(fa[k] - fb[k]), den += fa[k];
  }
  return num / den;
}

}  // namespace regard::heatmap::test_scenes
