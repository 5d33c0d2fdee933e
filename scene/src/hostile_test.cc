// glTF files written to attack the loader: each must fail with a short message naming the file and
// what is wrong (or load with a warning), never crash, allocate what the file does not hold, or read
// a file outside the scene's folder.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "regard/core/files.h"
#include "regard/scene/scene.h"
#include "regard/scene/targets.h"
#include "regard/scene/uv_raster.h"
#include "regard/testing/support.h"

namespace regard::scene {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string Base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const auto v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                   static_cast<unsigned char>(in[i + 2]);
    for (int s = 18; s >= 0; s -= 6) out += k[(v >> s) & 63];
  }
  if (i < in.size()) {
    const auto v = (static_cast<unsigned char>(in[i]) << 16) |
                   (i + 1 < in.size() ? static_cast<unsigned char>(in[i + 1]) << 8 : 0);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

// One triangle with UVs: positions (36 bytes) then UVs (24 bytes) in one buffer.
std::string TriangleBytes() {
  const float p[] = {0, 0, 0, 1, 0, 0, 0, 1, 0}, uv[] = {0, 0, 1, 0, 0, 1};
  std::string b(60, '\0');
  std::memcpy(b.data(), p, 36);
  std::memcpy(b.data() + 36, uv, 24);
  return b;
}

// A valid glTF of one triangle whose buffer is embedded; tests break one thing in it.
json Triangle() {
  return json::parse(R"({
    "asset": {"version": "2.0"},
    "scene": 0,
    "scenes": [{"nodes": [0]}],
    "nodes": [{"name": "Tri", "mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}}]}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
      {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}],
    "bufferViews": [
      {"buffer": 0, "byteOffset": 0, "byteLength": 36},
      {"buffer": 0, "byteOffset": 36, "byteLength": 24}],
    "buffers": [{"byteLength": 60}]
  })")
      .patch(json::array({{{"op", "add"},
                           {"path", "/buffers/0/uri"},
                           {"value", "data:application/octet-stream;base64," + Base64(TriangleBytes())}}}));
}

// JSON text and `bin` as a .glb (buffer 0 without a uri is the BIN chunk).
std::string Glb(std::string text, const std::string& bin, std::uint32_t version = 2) {
  while (text.size() % 4) text += ' ';
  std::string b = bin;
  while (b.size() % 4) b += '\0';
  std::string out = "glTF";
  auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
  u32(version);
  u32(static_cast<std::uint32_t>(12 + 8 + text.size() + (b.empty() ? 0 : 8 + b.size())));
  u32(static_cast<std::uint32_t>(text.size()));
  u32(0x4E4F534Au);
  out += text;
  if (!b.empty()) {
    u32(static_cast<std::uint32_t>(b.size()));
    u32(0x004E4942u);
    out += b;
  }
  return out;
}
std::string Glb(const json& doc, const std::string& bin, std::uint32_t version = 2) {
  return Glb(doc.dump(), bin, version);
}

std::string WithDeepExtras(const std::string& text, const std::string& deep) {
  std::string out = "{\"extras\":";
  out += deep;
  out += ',';
  out.append(text, 1, std::string::npos);
  return out;
}

class Hostile : public ::testing::Test {
 protected:
  fs::path dir_ = testing::TempDir() / ::testing::UnitTest::GetInstance()->current_test_info()->name();
  fs::path scene_dir_ = dir_ / "scene";
  void SetUp() override { fs::create_directories(scene_dir_); }

  fs::path Write(const std::string& name, const std::string& bytes) {
    const fs::path p = scene_dir_ / name;
    testing::WriteFile(p, bytes);
    return p;
  }
  // Loads `bytes` as scene/<name> and expects an error that names the file, says `says` and is short.
  void ExpectRefused(const std::string& name, const std::string& bytes, const std::string& says,
                     const LoadOptions& o = {}) {
    const fs::path p = Write(name, bytes);
    auto s = LoadScene(p.string(), o);
    ASSERT_FALSE(s.ok()) << name << " loaded";
    const std::string& msg = s.status().message();
    EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(says), std::string::npos) << msg;
    EXPECT_LT(msg.size(), 1000u) << "a long error: " << msg.substr(0, 200);
  }
};

// Other 3D formats, passed by mistake, are named as what they are, with how to convert them.
TEST_F(Hostile, OtherModelFormatsAreNamedWithHowToConvertThem) {
  const std::string convert = ", not glTF 2.0; regard reads glTF 2.0 (.gltf, .glb): convert it, e.g. in Blender";
  ExpectRefused("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "tri.obj: is a Wavefront OBJ file" + convert);
  ExpectRefused("model.stl", "solid model\nendsolid model\n", "is an STL file" + convert);
  ExpectRefused("shop.fbx", std::string("Kaydara FBX Binary  \0\x1a\0", 23), "is an FBX file" + convert);
  ExpectRefused("scan.ply", "ply\nformat ascii 1.0\n", "is a PLY file" + convert);
  ExpectRefused("room.dae", "<?xml version=\"1.0\"?><COLLADA/>", "is an XML file (COLLADA?)" + convert);
  ExpectRefused("room.blend", "BLENDER-v300", "is a Blender file" + convert);
  ExpectRefused("notes.gltf", "hello", "notes.gltf: not a glTF 2.0 file (neither a .glb nor JSON)");
  // A byte-order mark and white space before the JSON are fine.
  auto bom = LoadScene(Write("bom.gltf", "\xEF\xBB\xBF\n  " + Triangle().dump()).string());
  EXPECT_TRUE(bom.ok()) << bom.status().message();
}

TEST_F(Hostile, TheTriangleItselfLoads) {
  auto s = LoadScene(Write("tri.gltf", Triangle().dump()).string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->triangle_count(), 1u);
  EXPECT_TRUE(s->warnings.empty());
  json doc = Triangle();
  doc["buffers"][0].erase("uri");
  auto g = LoadScene(Write("tri.glb", Glb(doc, TriangleBytes())).string());
  ASSERT_TRUE(g.ok()) << g.status().message();
  EXPECT_EQ(g->triangle_count(), 1u);
}

TEST_F(Hostile, DeeplyNestedJsonIsRefusedBeforeAnyParserRecurses) {
  json doc = Triangle();
  std::string text = doc.dump();
  const std::string deep = std::string(20000, '[') + std::string(20000, ']');
  text = WithDeepExtras(text, deep);
  ExpectRefused("deep.gltf", text, "nests deeper than 128 levels");
  doc["buffers"][0].erase("uri");
  text = doc.dump();
  text = WithDeepExtras(text, deep);
  ExpectRefused("deep.glb", Glb(text, TriangleBytes()), "nests deeper than 128 levels");
}

TEST_F(Hostile, AnImagesByteRangeIsCheckedAgainstItsBuffer) {
  json doc = Triangle();
  doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 2147483647}});
  doc["images"] = json::array({{{"bufferView", 2}, {"mimeType", "image/png"}}});
  ExpectRefused("image.gltf", doc.dump(), "bufferViews[2]: bytes 0 + 2147483647 run past buffer 0 (60 bytes)");
  doc["buffers"][0].erase("uri");
  ExpectRefused("image.glb", Glb(doc, TriangleBytes()), "run past buffer 0");
}

TEST_F(Hostile, DeclaredCountsAreCheckedAgainstTheBytesBeforeAllocating) {
  json doc = Triangle();
  doc["accessors"][0]["count"] = 100000000;
  ExpectRefused("count.gltf", doc.dump(), "100000000 elements at offset 0 run past bufferView 0 (36 bytes)");
  // Counts that no byte backs: a sparse accessor without a bufferView is zeros plus its values.
  for (const std::uint64_t count : {std::uint64_t{1} << 28, std::uint64_t{1} << 30, std::uint64_t{1} << 32}) {
    doc = Triangle();
    doc["accessors"][0] = {{"componentType", 5126},
                           {"count", count},
                           {"type", "VEC3"},
                           {"sparse",
                            {{"count", 1},
                             {"indices", {{"bufferView", 1}, {"componentType", 5125}}},
                             {"values", {{"bufferView", 0}}}}}};
    ExpectRefused("sparse.gltf", doc.dump(), "that no data in the file backs");
  }
  doc = Triangle();
  doc["bufferViews"][0]["byteLength"] = 9223372036854775807LL;
  ExpectRefused("int64.gltf", doc.dump(), "bufferViews[0].byteLength: expected a size");
  doc = Triangle();
  doc["buffers"][0]["byteLength"] = 1e300;
  ExpectRefused("huge.gltf", doc.dump(), "buffers[0].byteLength: expected a size");
  // Morph targets without positions are zeros for every vertex and target.
  doc = Triangle();
  doc["meshes"][0]["primitives"][0]["targets"] = json::array();
  for (int t = 0; t < 20000; ++t) doc["meshes"][0]["primitives"][0]["targets"].push_back(json::object());
  doc["accessors"][0] = {{"componentType", 5126},
                         {"count", 300000},
                         {"type", "VEC3"},
                         {"sparse",
                          {{"count", 1},
                           {"indices", {{"bufferView", 1}, {"componentType", 5125}}},
                           {"values", {{"bufferView", 0}}}}}};
  doc["meshes"][0]["primitives"][0]["attributes"].erase("TEXCOORD_0");
  ExpectRefused("morph.gltf", doc.dump(), "morph targets: needs");
}

TEST_F(Hostile, BuffersAndImagesAreReadOnlyFromInsideTheScenesFolder) {
  testing::WriteFile(dir_ / "secret.txt", "the password is swordfish");
  json doc = Triangle();
  doc["images"] = json::array({{{"uri", "../secret.txt"}}});
  ExpectRefused("image_up.gltf", doc.dump(), "images[0].uri: ");
  ExpectRefused("image_up.gltf", doc.dump(), "lies outside the folder");
  doc = Triangle();
  doc["buffers"][0]["uri"] = "../secret.txt";
  doc["buffers"][0]["byteLength"] = 25;
  ExpectRefused("buffer_up.gltf", doc.dump(), "buffers[0].uri: ");
  doc["buffers"][0]["uri"] = (dir_ / "secret.txt").string();
  ExpectRefused("buffer_abs.gltf", doc.dump(), "is an absolute path");
  doc["buffers"][0]["uri"] = "file:///etc/passwd";
  ExpectRefused("buffer_url.gltf", doc.dump(), "is a URL");
  doc["buffers"][0]["uri"] = "%2E%2E/secret.txt";  // percent-encoded ../
  ExpectRefused("buffer_pct.gltf", doc.dump(), "lies outside the folder");
  // A symbolic link inside the folder that leads out of it.
  fs::create_symlink(dir_ / "secret.txt", scene_dir_ / "link.png");
  doc = Triangle();
  doc["images"] = json::array({{{"uri", "link.png"}}});
  ExpectRefused("image_link.gltf", doc.dump(), "lies outside the folder");
  // Unless the user names the folder: then the file is read, and refused as no image.
  LoadOptions o;
  o.resource_folders = {dir_.string()};
  ExpectRefused("image_link.gltf", doc.dump(), "image 0 (25 bytes) is not a PNG, JPEG, WebP or KTX2 image", o);
  // None of the refusals says what the file holds.
  auto s = LoadScene((scene_dir_ / "image_link.gltf").string(), o);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().message().find("swordfish"), std::string::npos) << s.status().message();
}

TEST_F(Hostile, AnImageInTheFolderIsReadPercentEncodedNamesIncluded) {
  Write("my texture.png", std::string("\x89PNG\r\n\x1a\n", 8) + "rest of a png");
  json doc = Triangle();
  doc["images"] = json::array({{{"uri", "my%20texture.png"}}});
  auto s = LoadScene(Write("ok.gltf", doc.dump()).string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  // The scene names the files it read besides itself (what a cache must hash), the buffer too.
  ASSERT_EQ(s->external_files.size(), 1u);
  EXPECT_EQ(fs::path(s->external_files[0]).filename(), "my texture.png");
  Write("tri.bin", TriangleBytes());
  doc["buffers"][0]["uri"] = "tri.bin";
  s = LoadScene(Write("ok_bin.gltf", doc.dump()).string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  ASSERT_EQ(s->external_files.size(), 2u);
  EXPECT_EQ(fs::path(s->external_files[0]).filename(), "my texture.png");
  EXPECT_EQ(fs::path(s->external_files[1]).filename(), "tri.bin");
  EXPECT_TRUE(fs::path(s->external_files[1]).is_absolute());
  Write("notes.png", "just text");
  doc["images"][0]["uri"] = "notes.png";
  ExpectRefused("text.gltf", doc.dump(), "image 0 (9 bytes) is not a PNG");
}

TEST_F(Hostile, WhatIsNotARegularFileIsRefused) {
  json doc = Triangle();
  doc["buffers"][0]["uri"] = ".";
  ExpectRefused("dot.gltf", doc.dump(), "is a folder, expected a regular file");
  ASSERT_EQ(::mkfifo((scene_dir_ / "fifo.bin").c_str(), 0600), 0);
  doc["buffers"][0]["uri"] = "fifo.bin";
  ExpectRefused("fifo.gltf", doc.dump(), "is a FIFO");
  ASSERT_EQ(::mkfifo((scene_dir_ / "scene_fifo.gltf").c_str(), 0600), 0);
  auto s = LoadScene((scene_dir_ / "scene_fifo.gltf").string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.status().message().find("is a FIFO"), std::string::npos) << s.status().message();
}

TEST_F(Hostile, AHugeDataUriThatDoesNotMatchIsNotEchoed) {
  json doc = Triangle();
  doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + std::string(4000000, 'A');
  doc["buffers"][0]["byteLength"] = 5000000;
  ExpectRefused("big.gltf", doc.dump(), "buffers[0].byteLength 5000000 but its data: URI holds 3000000 bytes");
  doc["buffers"][0]["uri"] = "data:application/octet-stream," + std::string(4000000, 'A');
  ExpectRefused("plain.gltf", doc.dump(), "a data: URI that is not base64");
}

TEST_F(Hostile, OlderGltfIsRefusedWithWhatToDo) {
  json doc = Triangle();
  doc["asset"]["version"] = "1.0";
  ExpectRefused("v1.gltf", doc.dump(), "asset.version '1.0'; regard reads glTF 2.0");
  doc = Triangle();
  doc["buffers"][0].erase("uri");
  ExpectRefused("v1.glb", Glb(doc, TriangleBytes(), 1), "GLB version 1 (glTF 1.0)");
  doc.erase("asset");
  ExpectRefused("noasset.glb", Glb(doc, TriangleBytes()), "asset.version is missing");
  // A .glb cut short, and one whose BIN chunk claims more than the file holds.
  doc = Triangle();
  doc["buffers"][0].erase("uri");
  const std::string glb = Glb(doc, TriangleBytes());
  ExpectRefused("cut.glb", glb.substr(0, glb.size() - 10), "(is it cut?)");
  std::string lying = glb;
  const std::uint32_t big = 1000;
  std::memcpy(lying.data() + 20 + doc.dump().size() + (4 - doc.dump().size() % 4) % 4, &big, 4);
  ExpectRefused("lying.glb", lying, "BIN chunk declares 1000 bytes");
}

TEST_F(Hostile, ARootListedTwiceIsRefusedAndNodesOutsideTheSceneAreLeftOut) {
  json doc = Triangle();
  doc["scenes"][0]["nodes"] = {0, 0, 0};
  ExpectRefused("thrice.gltf", doc.dump(), "lists node 0 'Tri' more than once");
  doc["scenes"][0]["nodes"] = json::array();
  auto s = LoadScene(Write("empty.gltf", doc.dump()).string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->triangle_count(), 0u);
  EXPECT_EQ(s->nodes[0].mesh, -1);  // so no command paints it
  ASSERT_EQ(s->warnings.size(), 1u);
  EXPECT_NE(s->warnings[0].find("1 node(s) with a mesh are not in the scene's node tree"), std::string::npos)
      << s->warnings[0];
  doc = Triangle();
  doc["nodes"][0]["scale"] = {1, 0, 1};
  auto z = LoadScene(Write("flat.gltf", doc.dump()).string());
  ASSERT_TRUE(z.ok()) << z.status().message();
  ASSERT_EQ(z->warnings.size(), 1u);
  EXPECT_NE(z->warnings[0].find("scaled to 0"), std::string::npos) << z->warnings[0];
}

TEST_F(Hostile, ATargetWithoutAreaIsLeftOutWithAWarning) {
  json doc = Triangle();
  // A second mesh whose triangle is a line: the same positions, repeated.
  doc["accessors"].push_back({{"bufferView", 0}, {"componentType", 5126}, {"count", 1}, {"type", "VEC3"}});
  doc["meshes"].push_back({{"primitives", {{{"attributes", {{"POSITION", 2}, {"TEXCOORD_0", 1}}}}}}});
  doc["meshes"][1]["primitives"][0]["indices"] = 3;
  doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 4}});
  doc["accessors"].push_back({{"bufferView", 2}, {"componentType", 5121}, {"count", 3}, {"type", "SCALAR"}});
  doc["accessors"][1]["count"] = 3;
  doc["accessors"][2]["count"] = 3;
  doc["nodes"].push_back({{"name", "Line"}, {"mesh", 1}});
  doc["scenes"][0]["nodes"] = {0, 1};
  auto s = LoadScene(Write("line.gltf", doc.dump()).string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  auto t = SelectTargets(*s, {});
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_EQ(t->targets.size(), 1u);
  EXPECT_EQ(t->targets[0].name, "Tri");
  ASSERT_EQ(t->warnings.size(), 1u);
  EXPECT_NE(t->warnings[0].find("1 node(s) have no surface area"), std::string::npos) << t->warnings[0];
  EXPECT_NE(t->warnings[0].find("'Line'"), std::string::npos) << t->warnings[0];
}

// Found by the glTF fuzzer: UVs of 1e14 overflowed the rasterizer's int pixel range (undefined
// behaviour; UBSan stops there). Clamped first, the texels inside are still found.
TEST(UvRaster, CoordinatesFarOutsideTheTextureAreClampedBeforeTheyBecomeInts) {
  int covered = 0, outside = 0;
  // Over the texture the triangle is the band 0 <= y < 8 (its long edge rises by 8 over 1.9e14):
  // 16 x 8 texel centres.
  RasterizeTriangle(Vec2d(-1.9e14, 0.0), Vec2d(16.0, 0.0), Vec2d(16.0, 8.0), 16, [&](int x, int y, const Vec3d&) {
    ++covered;
    outside += x < 0 || y < 0 || x >= 16 || y >= 16;
  });
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(covered, 16 * 8);
  int none = 0;
  RasterizeTriangle(Vec2d(1e300, 1e300), Vec2d(2e300, 1e300), Vec2d(1e300, 2e300), 16,
                    [&](int, int, const Vec3d&) { ++none; });
  EXPECT_EQ(none, 0);
}

// Found by the glTF fuzzer: a triangle whose UVs lie at 1e38 covers no texel centre, and the UV
// check's fallback to the texel under its centroid converted 1e38 to an int.
TEST(UvCheck, ATriangleFarOutsideTheTextureIsAllOutside) {
  Mesh m;
  m.positions = {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0)};
  m.uv[0] = {Vec2f(1e38f, 1e38f), Vec2f(1.0001e38f, 1e38f), Vec2f(1e38f, 1.0001e38f)};
  m.indices = {0, 1, 2};
  m.primitives.push_back({0, 1, -1, {true, false}});
  UvCheckOptions o;
  o.resolution = 64;
  const UvReport r = CheckUvs(m, o, nullptr);
  EXPECT_DOUBLE_EQ(r.surface_m2, 0.5);
  EXPECT_DOUBLE_EQ(r.outside_share, 1.0);
  EXPECT_DOUBLE_EQ(r.overlap_share, 0.0);
  EXPECT_TRUE(r.warn);
}

TEST_F(Hostile, LongChainsAndManyNodesLoadInLinearTime) {
  // A 100,000-deep chain: the cycle check walks each node once.
  json doc = Triangle();
  const int n = 100000;
  doc["nodes"] = json::array();
  for (int i = 0; i < n; ++i) {
    json node = json::object();
    node["name"] = std::to_string(i);
    if (i + 1 < n) node["children"] = {i + 1};
    if (i + 1 == n) node["mesh"] = 0;
    doc["nodes"].push_back(node);
  }
  auto s = LoadScene(Write("chain.gltf", doc.dump()).string());
  ASSERT_TRUE(s.ok()) << s.status().message();
  EXPECT_EQ(s->triangle_count(), 1u);
  EXPECT_EQ(s->nodes[n - 1].parent, n - 2);
  // A cycle somewhere in a long chain is still found.
  doc["nodes"][n - 1]["children"] = {n / 2};
  doc["nodes"][n / 2 - 1].erase("children");
  ExpectRefused("cycle.gltf", doc.dump(), "is its own ancestor");
}

}  // namespace
}  // namespace regard::scene
