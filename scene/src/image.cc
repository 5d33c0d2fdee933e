// Decoding a glTF texture's image (stb_image): the scene keeps images as the file's bytes, so that
// writing the document back leaves them as they were; renders decode them here when needed.
#include <stb_image.h>

#include <cstring>
#include <memory>

#include "document.h"
#include "regard/scene/scene.h"

namespace regard::scene {

Result<Image> DecodeTexture(const Scene& scene, int texture) {
  const std::string file = scene.source_file.empty() ? "the scene" : scene.source_file;
  if (!scene.document) return InvalidArgument(file + ": the scene has no glTF document to take images from");
  const tinygltf::Model& m = scene.document->model;
  if (texture < 0 || texture >= static_cast<int>(m.textures.size()))
    return NotFound(file + ": texture " + std::to_string(texture) + " does not exist (the file has " +
                    std::to_string(m.textures.size()) + ")");
  const int source = m.textures[static_cast<std::size_t>(texture)].source;
  if (source < 0 || source >= static_cast<int>(m.images.size()))
    return NotFound(file + ": texture " + std::to_string(texture) + " has no image");
  const tinygltf::Image& im = m.images[static_cast<std::size_t>(source)];
  const std::string label =
      file + ": image " + std::to_string(source) + (im.name.empty() ? "" : " (" + im.name + ")");
  if (im.image.empty()) return InvalidArgument(label + ": no image bytes were loaded");
  int w = 0, h = 0, channels = 0;
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(im.image.data(), static_cast<int>(im.image.size()), &w, &h, &channels, 4),
      &stbi_image_free);
  if (!pixels)
    return InvalidArgument(label + ": does not decode as PNG or JPEG (" + std::string(stbi_failure_reason()) +
                           ")");
  Image out;
  out.width = w, out.height = h;
  out.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  std::memcpy(out.rgba.data(), pixels.get(), out.rgba.size());
  return out;
}

}  // namespace regard::scene
