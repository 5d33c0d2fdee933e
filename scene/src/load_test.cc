#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "regard/scene/scene.h"
#include "regard/testing/support.h"

namespace regard::scene {
namespace {

const char* kModels = "gltf-assimp-testmodels/glTF2/";

std::string Model(const std::string& rel) { return std::string(kModels) + rel; }

TEST(LoadScene, BoxTexturedIsTheSameInAllThreeContainers) {
  REGARD_DATA_OR_SKIP(gltf, Model("BoxTextured-glTF/BoxTextured.gltf"));
  REGARD_DATA_OR_SKIP(glb, Model("BoxTextured-glTF-Binary/BoxTextured.glb"));
  REGARD_DATA_OR_SKIP(embedded, Model("BoxTextured-glTF-Embedded/BoxTextured.gltf"));
  std::vector<Scene> scenes;
  for (const auto& p : {gltf, glb, embedded}) {
    auto s = LoadScene(p.string());
    ASSERT_TRUE(s.ok()) << s.status().message();
    scenes.push_back(std::move(*s));
  }
  for (const Scene& s : scenes) {
    ASSERT_EQ(s.meshes.size(), 1u);
    const Mesh& m = s.meshes[0];
    EXPECT_EQ(m.positions.size(), 24u);  // a cube with split normals: 4 vertices a face
    EXPECT_EQ(m.triangle_count(), 12u);
    EXPECT_TRUE(m.HasUv(0));
    EXPECT_FALSE(m.HasUv(1));
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].base_color_texture, 0);
    EXPECT_FALSE(s.materials[0].double_sided);
    EXPECT_EQ(s.triangle_count(), 12u);
    EXPECT_EQ(m.positions, scenes[0].meshes[0].positions);
    EXPECT_EQ(m.uv[0], scenes[0].meshes[0].uv[0]);
    ASSERT_TRUE(s.document);
  }
  // The same box with doubleSided materials: read as such.
  REGARD_DATA_OR_SKIP(two_sided, Model("BoxTexcoords-glTF/boxTexcoords.gltf"));
  auto t = LoadScene(two_sided.string());
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_FALSE(t->materials.empty());
  for (const Material& mat : t->materials) EXPECT_TRUE(mat.double_sided) << mat.name;
  // The unit cube: every coordinate is ±0.5.
  for (const Vec3f& p : scenes[0].meshes[0].positions)
    for (int k = 0; k < 3; ++k) EXPECT_FLOAT_EQ(std::abs(p[k]), 0.5f);
}

TEST(LoadScene, TwoCylinderEngineHasItsHierarchyAndNoUvs) {
  REGARD_DATA_OR_SKIP(path, Model("2CylinderEngine-glTF-Binary/2CylinderEngine.glb"));
  auto s = LoadScene(path.string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->meshes.size(), 29u);
  EXPECT_EQ(s->nodes.size(), 82u);
  for (const Mesh& m : s->meshes) EXPECT_FALSE(m.HasUv(0)) << m.name;
  EXPECT_GT(s->triangle_count(), 100000u);
  // Depth of the hierarchy: some node lies several levels below a root.
  int deepest = 0;
  for (const Node& n : s->nodes) {
    int d = 0;
    for (int p = n.parent; p >= 0; p = s->nodes[p].parent) ++d;
    deepest = std::max(deepest, d);
  }
  EXPECT_GE(deepest, 3);
}

TEST(LoadScene, StripsAndFansAreTriangulatedPointsAndLinesLeftOutWithAWarning) {
  // The asset generator's Mesh_PrimitiveMode files draw one quad in each mode.
  for (int i = 0; i <= 15; ++i) {
    const std::string name = "glTF-Asset-Generator/Mesh_PrimitiveMode/Mesh_PrimitiveMode_" +
                             std::string(i < 10 ? "0" : "") + std::to_string(i) + ".gltf";
    REGARD_DATA_OR_SKIP(path, Model(name));
    auto s = LoadScene(path.string());
    ASSERT_TRUE(s.ok()) << name << ": " << s.status().message();
    const bool surface = i == 4 || i == 5 || i == 6 || i >= 11;
    ASSERT_EQ(s->meshes.size(), 1u);
    const Mesh& m = s->meshes[0];
    if (!surface) {
      EXPECT_EQ(m.triangle_count(), 0u) << name;
      ASSERT_FALSE(s->warnings.empty()) << name;
      EXPECT_NE(s->warnings.back().find("has no surface"), std::string::npos) << s->warnings.back();
      continue;
    }
    ASSERT_EQ(m.triangle_count(), 2u) << name;
    // Both triangles wind the same way and together cover the quad: their areas are equal and
    // their normals agree.
    Vec3d normal[2];
    double area = 0;
    for (int t = 0; t < 2; ++t) {
      const Vec3d a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]),
          c(m.positions[m.indices[3 * t + 2]]);
      normal[t] = glm::cross(b - a, c - a);
      area += 0.5 * glm::length(normal[t]);
    }
    EXPECT_GT(glm::dot(normal[0], normal[1]), 0) << name;
    EXPECT_NEAR(area, 1.0, 1e-6) << name;  // a 1 m quad
  }
}

TEST(LoadScene, MorphTargetsAndSkinsAreRead) {
  REGARD_DATA_OR_SKIP(morph, Model("glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf"));
  auto s = LoadScene(morph.string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  ASSERT_EQ(s->meshes.size(), 1u);
  EXPECT_EQ(s->meshes[0].morph_deltas.size(), 2u);
  ASSERT_EQ(s->animations.size(), 1u);
  ASSERT_FALSE(s->animations[0].channels.empty());
  EXPECT_EQ(s->animations[0].channels[0].path, AnimatedPath::kWeights);
  EXPECT_GT(s->animations[0].duration_s, 0);

  REGARD_DATA_OR_SKIP(skin, Model("simple_skin/simple_skin.gltf"));
  auto k = LoadScene(skin.string());
  ASSERT_TRUE(k.ok()) << k.status().message();
  ASSERT_EQ(k->skins.size(), 1u);
  EXPECT_EQ(k->skins[0].joints.size(), 2u);
  EXPECT_FALSE(k->meshes[0].joints.empty());
  EXPECT_FALSE(k->animations.empty());
}

// Each malformed file fails with a message naming the file and what is wrong.
struct Bad {
  const char* file;
  const char* says;
};
class Malformed : public ::testing::TestWithParam<Bad> {};

TEST_P(Malformed, FailsWithAMessageNamingTheFileAndTheObject) {
  REGARD_DATA_OR_SKIP(path, Model(GetParam().file));
  auto s = LoadScene(path.string());
  ASSERT_FALSE(s.ok()) << GetParam().file << " loaded";
  const std::string& msg = s.status().message();
  EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find(GetParam().says), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    AssimpRegressionFiles, Malformed,
    ::testing::Values(
        Bad{"IndexOutOfRange/IndexOutOfRange.gltf", "out of range"},
        Bad{"IndexOutOfRange/AllIndicesOutOfRange.gltf", "out of range"},
        Bad{"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "not finite"},
        Bad{"RecursiveNodes/RecursiveNodes.gltf", "node 0"},
        Bad{"MissingBin/BoxTextured.gltf", "buffers[0].uri: "},
        Bad{"IncorrectVertexArrays/Cube.gltf", "run past buffer 0"},
        Bad{"wrongTypes/badArray.gltf", "meshes[0].primitives: expected an array, found an object"},
        Bad{"wrongTypes/badNumber.gltf", "normalTexture.scale: expected a number, found a string"},
        Bad{"wrongTypes/badObject.gltf", "pbrMetallicRoughness: expected an object, found an array"},
        Bad{"wrongTypes/badString.gltf", "name: expected a string, found 42"},
        Bad{"wrongTypes/badUint.gltf", "baseColorTexture.index: expected an index"},
        Bad{"wrongTypes/badExtension.gltf", "extensions.KHR_texture_transform: expected an object"},
        Bad{"SchemaFailures/sceneWrongType.gltf", "scene: expected an index"}));

TEST(LoadScene, TheDemoRoomLoadsWithCleanUvs) {
  // examples/room.gltf, written by examples/make_room.py: a room, three posters, a shelf.
  auto s = LoadScene((testing::SourceDir() / "examples/room.gltf").string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->nodes.size(), 5u);
  EXPECT_EQ(s->triangle_count(), 12u + 3 * 2u + 12u);
  ASSERT_GE(s->FindNode("Poster.B"), 0);
  EXPECT_TRUE(s->warnings.empty());
}

TEST(LoadScene, MissingFileAndNotGltf) {
  auto s = LoadScene("/nonexistent/scene.glb");
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("no such file"), std::string::npos);
  const auto p = testing::TempDir() / "cut.glb";
  testing::WriteFile(p, std::string_view("glTF\x02\x00\x00\x00", 8));
  auto c = LoadScene(p.string());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find(p.string()), std::string::npos) << c.status().message();
}

}  // namespace
}  // namespace regard::scene
