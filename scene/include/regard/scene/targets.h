// Targets: the nodes that get Attention Textures, chosen by name patterns (every other node still
// occludes), and the UV checks of the paper's section 6.4 — a texture can only hold attention
// faithfully where each texel belongs to one place on the surface.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/scene/scene.h"

namespace regard::scene {

struct TargetOptions {
  // Shell-style patterns on node names ('*', '?', '[...]'); a node is a target if any matches.
  // Empty: every node with triangles and TEXCOORD_<uv_set>.
  std::vector<std::string> patterns;
  // Nodes that show the same mesh share one texture (all copies of a sign aggregate into one);
  // otherwise each node has its own.
  bool share_instances = false;
  int uv_set = 0;  // 0 or 1: TEXCOORD_0 or TEXCOORD_1
};

struct Target {
  std::string name;  // the node's name, or the mesh's name when instances share
  int mesh = -1;
  std::vector<int> nodes;  // the nodes whose attention goes into this target's texture
};

struct TargetSet {
  std::vector<Target> targets;
  std::vector<int> target_of_node;    // node -> index into targets, -1 if not a target
  std::vector<std::string> warnings;  // nodes left out of the default selection, and why
};

// Errors: a pattern that matches no node; a matched node without triangles or without UVs (it
// cannot hold a texture — it still occludes as a non-target).
Result<TargetSet> SelectTargets(const Scene& scene, const TargetOptions& options);

struct UvCheckOptions {
  int uv_set = 0;
  int resolution = 512;              // texels per side of the check raster
  double warn_overlap_share = 0.01;  // warn above 1 % of the surface in overlapping UVs
  std::string Check() const;
};

struct UvReport {
  double surface_m2 = 0;       // the mesh's area in its own frame
  double overlap_share = 0;    // share of the surface whose texels other surface also covers
  double outside_share = 0;    // share of the surface whose UVs leave [0, 1]²
  std::size_t degenerate = 0;  // triangles with zero UV area (no texel of their own)
  bool warn = false;           // overlap or outside above the thresholds
};

// Rasterizes the mesh's triangles into UV space (texel centres, top-left fill rule, so that shared
// edges are covered once). If `rgb` is given, it receives a resolution² RGB image: the UV layout in
// grey, overlapping texels in red, the rest black. Row 0 is v = 0: glTF puts UV (0, 0) at an image's
// first pixel, so the image lies over the target's own texture as it is.
UvReport CheckUvs(const Mesh& mesh, const UvCheckOptions& options, std::vector<std::uint8_t>* rgb = nullptr);

// Writes an 8-bit RGB image as PNG; an error names the path.
Status WritePng(const std::string& path, int width, int height, const std::vector<std::uint8_t>& rgb);

}  // namespace regard::scene
