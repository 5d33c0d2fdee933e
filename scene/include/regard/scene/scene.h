// The model of the space the viewers were in: a glTF 2.0 scene (.gltf with external or embedded
// buffers, or .glb), loaded with tinygltf into flat arrays.
//
// Units are metres and the world frame is glTF's (right-handed, +Y up), as everywhere in regard.
// What is kept:
//  - the node hierarchy with each node's rest transform (translation, rotation, scale; a glTF
//    matrix is decomposed on load);
//  - triangle meshes: positions in the mesh's own frame, TEXCOORD_0/1, one index triple per
//    triangle (strips and fans triangulated), the material of each primitive; points and lines have
//    no surface to look at and are left out with a warning;
//  - morph targets (position deltas) and skins (joints, weights, inverse bind matrices);
//  - animations (translation, rotation, scale, morph weights; linear, step, cubic spline);
//  - the glTF document itself, so that exporters can write the scene back with its materials and
//    textures and new Attention Textures.
// A malformed file (an index out of range, a non-finite position, a wrong type, a missing buffer,
// a node that is its own ancestor) is an error naming the file and the glTF object.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/core/status.h"

namespace regard::scene {

using Mat4d = glm::dmat4;
using Vec4f = glm::vec4;

// A run of triangles of one glTF primitive.
struct Primitive {
  std::uint32_t first_triangle = 0, triangle_count = 0;
  int material = -1;                // index into Scene::materials; -1: glTF's default material
  bool has_uv[2] = {false, false};  // TEXCOORD_0, TEXCOORD_1 present on this primitive
};

struct Mesh {
  std::string name;                    // the glTF name, or "mesh N"
  std::vector<Vec3f> positions;        // the mesh's frame (the node's), metres
  std::vector<Vec2f> uv[2];            // TEXCOORD_0/1, one per vertex, or empty where no primitive has it
                                       // (NaN on the vertices of primitives without it)
  std::vector<std::uint32_t> indices;  // three per triangle, into positions
  std::vector<Primitive> primitives;   // the triangle primitives, in glTF order
  // Morph targets: one position delta per vertex and target; the mesh's default weights.
  std::vector<std::vector<Vec3f>> morph_deltas;
  std::vector<float> morph_weights;
  // Skinning: four joints (indices into the skin's joint list) and weights per vertex, or empty.
  std::vector<glm::u16vec4> joints;
  std::vector<Vec4f> weights;

  std::size_t triangle_count() const { return indices.size() / 3; }
  bool HasUv(int set) const;  // every primitive has TEXCOORD_<set>
};

struct Node {
  std::string name;  // the glTF name, or "node N"
  int parent = -1;
  std::vector<int> children;
  int mesh = -1, skin = -1;
  // The rest transform parent_from_node = T · R · S.
  Vec3d translation{0.0};
  Quatd rotation{1.0, 0.0, 0.0, 0.0};
  Vec3d scale{1.0};
  std::vector<float> morph_weights;  // the node's weights, overriding the mesh's; empty if none
};

struct Skin {
  std::string name;
  std::vector<int> joints;          // node indices
  std::vector<Mat4d> inverse_bind;  // one per joint (identity where the file gives none)
};

enum class AnimatedPath : std::uint8_t { kTranslation, kRotation, kScale, kWeights };
enum class Interpolation : std::uint8_t { kLinear, kStep, kCubicSpline };

// One animated property of one node. `values` holds `components` floats per key (cubic splines:
// in-tangent, value, out-tangent per key, as glTF stores them); rotations are x, y, z, w.
struct Channel {
  int node = -1;
  AnimatedPath path = AnimatedPath::kTranslation;
  Interpolation interpolation = Interpolation::kLinear;
  int components = 3;
  std::vector<float> times;  // seconds from the animation's start, increasing
  std::vector<float> values;
};

struct Animation {
  std::string name;  // the glTF name, or "animation N"
  std::vector<Channel> channels;
  double duration_s = 0;  // the last key time over all channels
};

struct Material {
  std::string name;
  int base_color_texture = -1;  // glTF texture index, -1 if none
  int base_color_uv = 0;        // the UV set that texture uses (its texCoord)
  Vec4f base_color{1.0f};       // baseColorFactor: linear RGB and alpha, times the texture's
  // Glass and other surfaces one looks through: alphaMode BLEND with a base-colour alpha of at most
  // 0.5, or KHR_materials_transmission with a factor above 0. Rays pass through them (no point of
  // regard on a shop window, no occlusion by it); they can still be targets.
  bool see_through = false;
  // glTF doubleSided: both sides are surfaces (a leaf, a sign, a wall drawn from either side), so a
  // look may land on the back. The bakers still paint front faces only.
  bool double_sided = false;
};

struct Document;  // the glTF document as loaded (opaque; see scene/src/document.h)

struct Scene {
  std::string source_file;
  std::vector<Node> nodes;
  std::vector<int> roots;  // the root nodes of the file's default scene (or of scene 0)
  std::vector<Mesh> meshes;
  std::vector<Skin> skins;
  std::vector<Animation> animations;
  std::vector<Material> materials;
  std::vector<std::string> warnings;  // what was left out or repaired, each naming the glTF object
  // The files the scene was read from besides source_file (external buffers and images, resolved,
  // sorted): what a cache of anything computed from the scene hashes too.
  std::vector<std::string> external_files;
  std::shared_ptr<const Document> document;

  int FindNode(const std::string& name) const;  // -1 if none
  std::size_t triangle_count() const;           // over all mesh instances of the node tree
};

// A scene file is untrusted input (it comes from colleagues, the web, asset stores). LoadScene
// checks every declared count, offset and length against the bytes the file holds before it
// allocates for them, and reads external buffers and images only from the scene's own folder and
// `resource_folders` (URIs are resolved with symbolic links followed and must stay inside; URLs and
// absolute paths are refused). An image that is not a PNG, JPEG, WebP or KTX2 image is refused, so
// that no other file's bytes reach the GLBs regard writes.
struct LoadOptions {
  std::vector<std::string> resource_folders;  // besides the scene's folder
};

Result<Scene> LoadScene(const std::string& path, const LoadOptions& options = {});

// A decoded image: 8-bit RGBA as the file holds it (colour textures: sRGB), row 0 at the top
// (glTF's UV (0, 0) is its first pixel).
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // width · height · 4
};
// The image behind glTF texture `texture` of a loaded scene (PNG or JPEG, decoded with stb_image).
// Errors: no such texture or image, bytes that do not decode (naming the image).
Result<Image> DecodeTexture(const Scene& scene, int texture);

// The rest transform of a node as a matrix, parent_from_node = T · R · S.
Mat4d LocalMatrix(const Vec3d& translation, const Quatd& rotation, const Vec3d& scale);

}  // namespace regard::scene
