#include "regard/scene/write.h"

#include <gtest/gtest.h>

#include "document.h"
#include "regard/testing/support.h"

namespace regard::scene {
namespace {

TEST(WriteSceneWithOverlays, KeepsTheOriginalTextureAndAddsTheOverlayAsEmissive) {
  REGARD_DATA_OR_SKIP(box, "gltf-assimp-testmodels/glTF2/BoxTextured-glTF/BoxTextured.gltf");
  auto s = LoadScene(box.string());
  ASSERT_TRUE(s.ok());
  const int node = [&] {
    for (std::size_t i = 0; i < s->nodes.size(); ++i)
      if (s->nodes[i].mesh >= 0) return static_cast<int>(i);
    return -1;
  }();
  // A 1x1 PNG (the bytes of any PNG: they are copied as they are).
  const std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A, 1, 2, 3};
  for (const char* ext : {".glb", ".gltf"}) {
    const auto out = (testing::TempDir() / (std::string("box_attention") + ext)).string();
    ASSERT_TRUE(WriteSceneWithOverlays(*s, {TextureOverlay{{node}, png, "attention Box", 0}}, out).ok())
        << ext;
    auto back = LoadScene(out);
    ASSERT_TRUE(back.ok()) << back.status().message();
    const tinygltf::Model& m = back->document->model;
    ASSERT_EQ(m.images.size(), 2u);  // the Cesium logo, then the overlay
    EXPECT_EQ(m.images[1].image, std::vector<unsigned char>(png.begin(), png.end()));
    EXPECT_EQ(m.images[0].image, s->document->model.images[0].image);  // the original, byte for byte
    const tinygltf::Mesh& mesh =
        m.meshes[static_cast<std::size_t>(m.nodes[static_cast<std::size_t>(node)].mesh)];
    const tinygltf::Material& mat = m.materials[static_cast<std::size_t>(mesh.primitives[0].material)];
    EXPECT_EQ(m.textures[static_cast<std::size_t>(mat.emissiveTexture.index)].source, 1);
    EXPECT_EQ(mat.pbrMetallicRoughness.baseColorTexture.index, 0);  // still the logo
    EXPECT_EQ(back->triangle_count(), 12u);
  }
  Scene built;
  EXPECT_FALSE(WriteSceneWithOverlays(built, {}, (testing::TempDir() / "x.glb").string()).ok());
}

}  // namespace
}  // namespace regard::scene
