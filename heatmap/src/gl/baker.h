// The OpenGL baker (internal to heatmap/; MakeBaker is its door): the paper's GPU procedure on a
// headless context. Per viewing event, for each target node the Gaussian's support reaches, the
// target's triangles are drawn into its Attention Texture in UV space (a vertex's position is its
// texture coordinate), and the fragment shader evaluates the 3D Gaussian at the surface point
// behind each texel centre, the facing test and, with `shadowmap` visibility, each eye's depth map
// (rendered per event from the eye over the support's cone, the scene's opaque triangles, linear
// distance in an R32F target) with the CPU baker's slope-scaled bias. Fragments add into R32F
// textures by blending; every `kFlushEvents` events the touched textures are read back and summed
// into the double AttentionTextures, so precision is the CPU baker's over any number of events.
// The context is current on the thread that made the baker: Bake must be called from it.
#pragma once

#include <memory>

#include "regard/heatmap/bake.h"

namespace regard::heatmap::gl {

// Errors: no EGL display or context (naming why), visibility `exact` (the GPU procedure has depth
// maps only: use shadowmap, or the cpu backend), a shader or GL error.
Result<std::unique_ptr<Baker>> MakeGlBaker(const scene::Scene& scene, const scene::TargetSet& targets,
                                           const scene::Motion* motion, const BakeOptions& options);

}  // namespace regard::heatmap::gl
