// Writing a loaded scene back as glTF with extra textures laid over chosen nodes: each overlay
// becomes the emissive texture of (copies of) its node's materials, on the given UV set, so that the
// original materials and textures stay as they were and the overlay glows on top — how Attention
// Textures open in Blender or any glTF viewer. Images are embedded (self-contained .gltf or .glb).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "regard/core/status.h"
#include "regard/scene/scene.h"

namespace regard::scene {

struct TextureOverlay {
  std::vector<int> nodes;         // the nodes that show it
  std::vector<std::uint8_t> png;  // the image file's bytes (PNG)
  std::string name;               // the image's name in the file
  int uv_set = 0;
};

// `path` ends in .glb (binary) or .gltf (JSON with data URIs). Errors: a scene not loaded from a
// file (nothing to write back), a node index out of range, a write failure (naming the path).
Status WriteSceneWithOverlays(const Scene& scene, const std::vector<TextureOverlay>& overlays,
                              const std::string& path);

}  // namespace regard::scene
