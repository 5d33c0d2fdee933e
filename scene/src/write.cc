#include "regard/scene/write.h"

#include <algorithm>
#include <filesystem>

#include "document.h"

namespace regard::scene {
namespace {

std::string MimeOf(const tinygltf::Image& image) {
  if (!image.mimeType.empty()) return image.mimeType;
  std::string ext = std::filesystem::path(image.uri).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" ? "image/jpeg" : "image/png";
}

// Appends bytes to buffer 0 (4-byte aligned) as a new bufferView; returns its index.
int AppendView(tinygltf::Model* m, const std::vector<unsigned char>& bytes) {
  if (m->buffers.empty()) m->buffers.emplace_back();
  tinygltf::Buffer& b = m->buffers[0];
  while (b.data.size() % 4) b.data.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = b.data.size();
  v.byteLength = bytes.size();
  b.data.insert(b.data.end(), bytes.begin(), bytes.end());
  m->bufferViews.push_back(v);
  return static_cast<int>(m->bufferViews.size()) - 1;
}

}  // namespace

Status WriteSceneWithOverlays(const Scene& scene, const std::vector<TextureOverlay>& overlays,
                              const std::string& path) {
  if (!scene.document)
    return InvalidArgument(path + ": only a scene loaded from a glTF file can be written back");
  tinygltf::Model m = scene.document->model;
  // Every image into the binary buffer, as the file's own bytes (no re-encoding, no external files).
  for (tinygltf::Image& image : m.images) {
    if (image.bufferView >= 0 || image.image.empty()) continue;
    image.mimeType = MimeOf(image);
    image.bufferView = AppendView(&m, image.image);
    image.uri.clear();
    image.image.clear();
    image.as_is = false;
  }
  for (const TextureOverlay& o : overlays) {
    tinygltf::Image image;
    image.name = o.name;
    image.mimeType = "image/png";
    image.bufferView = AppendView(&m, std::vector<unsigned char>(o.png.begin(), o.png.end()));
    m.images.push_back(image);
    tinygltf::Texture texture;
    texture.name = o.name;
    texture.source = static_cast<int>(m.images.size()) - 1;
    m.textures.push_back(texture);
    const int tex = static_cast<int>(m.textures.size()) - 1;
    for (int n : o.nodes) {
      if (n < 0 || n >= static_cast<int>(m.nodes.size()) || m.nodes[static_cast<std::size_t>(n)].mesh < 0)
        return InvalidArgument(path + ": overlay '" + o.name + "': node " + std::to_string(n) +
                               " has no mesh");
      // A copy of the node's mesh whose primitives use copies of their materials with the overlay.
      tinygltf::Mesh mesh = m.meshes[static_cast<std::size_t>(m.nodes[static_cast<std::size_t>(n)].mesh)];
      mesh.name += " (attention)";
      for (tinygltf::Primitive& p : mesh.primitives) {
        tinygltf::Material mat =
            p.material >= 0 ? m.materials[static_cast<std::size_t>(p.material)] : tinygltf::Material{};
        mat.name = (mat.name.empty() ? std::string("material") : mat.name) + " + " + o.name;
        mat.emissiveTexture.index = tex;
        mat.emissiveTexture.texCoord = o.uv_set;
        mat.emissiveFactor = {1.0, 1.0, 1.0};
        m.materials.push_back(mat);
        p.material = static_cast<int>(m.materials.size()) - 1;
      }
      m.meshes.push_back(mesh);
      m.nodes[static_cast<std::size_t>(n)].mesh = static_cast<int>(m.meshes.size()) - 1;
    }
  }
  if (!m.buffers.empty()) m.buffers[0].uri.clear();
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  tinygltf::TinyGLTF writer;
  const bool binary = ext == ".glb";
  if (!writer.WriteGltfSceneToFile(&m, path, /*embedImages=*/true, /*embedBuffers=*/true,
                                   /*prettyPrint=*/!binary, binary))
    return IoError(path + ": cannot write the glTF file");
  return OkStatus();
}

}  // namespace regard::scene
