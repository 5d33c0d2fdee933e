#include "schema.h"

#include <cmath>
#include <cstdint>

#include <map>
#include <nlohmann/json.hpp>

namespace regard::scene {
namespace {

using json = nlohmann::json;

enum class Kind {
  kString,
  kNumber,
  kBool,
  kIndex,  // an index into an array: 0 .. 2^31 - 1 (tinygltf keeps them as int)
  kSize,   // a byte length, offset or count: 0 .. 2^53
  kIndices,
  kNumbers,
  kStrings,
  kObject,
  kObjects,
  kIndexMap
};
struct Rule {
  Kind kind;
  const char* schema = nullptr;  // the schema of nested objects (kObject, kObjects)
};
using Schema = std::map<std::string, Rule>;

const std::map<std::string, Schema>& Schemas() {
  static const std::map<std::string, Schema> s = {
      {"root",
       {{"asset", {Kind::kObject, "asset"}},
        {"scene", {Kind::kIndex}},
        {"scenes", {Kind::kObjects, "scene"}},
        {"nodes", {Kind::kObjects, "node"}},
        {"meshes", {Kind::kObjects, "mesh"}},
        {"accessors", {Kind::kObjects, "accessor"}},
        {"bufferViews", {Kind::kObjects, "bufferView"}},
        {"buffers", {Kind::kObjects, "buffer"}},
        {"materials", {Kind::kObjects, "material"}},
        {"textures", {Kind::kObjects, "texture"}},
        {"images", {Kind::kObjects, "image"}},
        {"samplers", {Kind::kObjects, "sampler"}},
        {"skins", {Kind::kObjects, "skin"}},
        {"animations", {Kind::kObjects, "animation"}},
        {"cameras", {Kind::kObjects, "camera"}},
        {"extensionsUsed", {Kind::kStrings}},
        {"extensionsRequired", {Kind::kStrings}}}},
      {"asset",
       {{"version", {Kind::kString}}, {"generator", {Kind::kString}}, {"minVersion", {Kind::kString}}}},
      {"scene", {{"nodes", {Kind::kIndices}}}},
      {"node",
       {{"children", {Kind::kIndices}},
        {"mesh", {Kind::kIndex}},
        {"skin", {Kind::kIndex}},
        {"camera", {Kind::kIndex}},
        {"matrix", {Kind::kNumbers}},
        {"translation", {Kind::kNumbers}},
        {"rotation", {Kind::kNumbers}},
        {"scale", {Kind::kNumbers}},
        {"weights", {Kind::kNumbers}}}},
      {"mesh", {{"primitives", {Kind::kObjects, "primitive"}}, {"weights", {Kind::kNumbers}}}},
      {"primitive",
       {{"attributes", {Kind::kIndexMap}},
        {"indices", {Kind::kIndex}},
        {"material", {Kind::kIndex}},
        {"mode", {Kind::kIndex}},
        {"targets", {Kind::kObjects, "target"}}}},
      {"target", {}},  // an attribute map: checked as kIndexMap below
      {"accessor",
       {{"bufferView", {Kind::kIndex}},
        {"byteOffset", {Kind::kSize}},
        {"componentType", {Kind::kIndex}},
        {"normalized", {Kind::kBool}},
        {"count", {Kind::kSize}},
        {"type", {Kind::kString}},
        {"max", {Kind::kNumbers}},
        {"min", {Kind::kNumbers}},
        {"sparse", {Kind::kObject, "sparse"}}}},
      {"sparse",
       {{"count", {Kind::kSize}},
        {"indices", {Kind::kObject, "sparseIndices"}},
        {"values", {Kind::kObject, "sparseValues"}}}},
      {"sparseIndices",
       {{"bufferView", {Kind::kIndex}}, {"byteOffset", {Kind::kSize}}, {"componentType", {Kind::kIndex}}}},
      {"sparseValues", {{"bufferView", {Kind::kIndex}}, {"byteOffset", {Kind::kSize}}}},
      {"bufferView",
       {{"buffer", {Kind::kIndex}},
        {"byteOffset", {Kind::kSize}},
        {"byteLength", {Kind::kSize}},
        {"byteStride", {Kind::kIndex}},
        {"target", {Kind::kIndex}}}},
      {"buffer", {{"uri", {Kind::kString}}, {"byteLength", {Kind::kSize}}}},
      {"material",
       {{"pbrMetallicRoughness", {Kind::kObject, "pbr"}},
        {"normalTexture", {Kind::kObject, "textureInfo"}},
        {"occlusionTexture", {Kind::kObject, "textureInfo"}},
        {"emissiveTexture", {Kind::kObject, "textureInfo"}},
        {"emissiveFactor", {Kind::kNumbers}},
        {"alphaMode", {Kind::kString}},
        {"alphaCutoff", {Kind::kNumber}},
        {"doubleSided", {Kind::kBool}}}},
      {"pbr",
       {{"baseColorFactor", {Kind::kNumbers}},
        {"baseColorTexture", {Kind::kObject, "textureInfo"}},
        {"metallicFactor", {Kind::kNumber}},
        {"roughnessFactor", {Kind::kNumber}},
        {"metallicRoughnessTexture", {Kind::kObject, "textureInfo"}}}},
      {"textureInfo",
       {{"index", {Kind::kIndex}},
        {"texCoord", {Kind::kIndex}},
        {"scale", {Kind::kNumber}},
        {"strength", {Kind::kNumber}}}},
      {"texture", {{"sampler", {Kind::kIndex}}, {"source", {Kind::kIndex}}}},
      {"image", {{"uri", {Kind::kString}}, {"mimeType", {Kind::kString}}, {"bufferView", {Kind::kIndex}}}},
      {"sampler",
       {{"magFilter", {Kind::kIndex}},
        {"minFilter", {Kind::kIndex}},
        {"wrapS", {Kind::kIndex}},
        {"wrapT", {Kind::kIndex}}}},
      {"skin",
       {{"inverseBindMatrices", {Kind::kIndex}}, {"skeleton", {Kind::kIndex}}, {"joints", {Kind::kIndices}}}},
      {"animation",
       {{"channels", {Kind::kObjects, "channel"}}, {"samplers", {Kind::kObjects, "animationSampler"}}}},
      {"channel", {{"sampler", {Kind::kIndex}}, {"target", {Kind::kObject, "channelTarget"}}}},
      {"channelTarget", {{"node", {Kind::kIndex}}, {"path", {Kind::kString}}}},
      {"animationSampler",
       {{"input", {Kind::kIndex}}, {"output", {Kind::kIndex}}, {"interpolation", {Kind::kString}}}},
      {"camera", {{"type", {Kind::kString}}}},
  };
  return s;
}

std::string Found(const json& v) {
  switch (v.type()) {
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float:
      return v.dump();
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "null";
  }
}

// A non-negative integer up to `max` (a float with an integral value counts, as JSON has one number type).
bool IsWhole(const json& v, double max) {
  if (v.is_number_unsigned()) return static_cast<double>(v.get<std::uint64_t>()) <= max;
  if (v.is_number_integer()) return v.get<std::int64_t>() >= 0 && static_cast<double>(v.get<std::int64_t>()) <= max;
  if (!v.is_number_float()) return false;
  const double d = v.get<double>();
  return d >= 0 && d <= max && d == std::floor(d);
}
bool IsIndex(const json& v) { return IsWhole(v, 2147483647.0); }
bool IsSize(const json& v) { return IsWhole(v, 9007199254740992.0); }

class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  Status Object(const json& v, const std::string& schema, const std::string& path) const {
    if (!v.is_object()) return Wrong(path, "an object", v);
    if (schema == "target") return IndexMap(v, path);
    const Schema& s = Schemas().at(schema);
    for (const auto& [key, value] : v.items()) {
      const std::string at = path.empty() ? key : path + "." + key;
      if (key == "name" && !value.is_string()) return Wrong(at, "a string", value);
      if (key == "extensions") {
        if (!value.is_object()) return Wrong(at, "an object", value);
        for (const auto& [ext, body] : value.items())
          if (!body.is_object()) return Wrong(at + "." + ext, "an object", body);
        continue;
      }
      auto rule = s.find(key);
      if (rule == s.end()) continue;
      REGARD_RETURN_IF_ERROR(Value(value, rule->second, at));
    }
    return OkStatus();
  }

 private:
  Status Value(const json& v, const Rule& r, const std::string& at) const {
    switch (r.kind) {
      case Kind::kString:
        return v.is_string() ? OkStatus() : Wrong(at, "a string", v);
      case Kind::kNumber:
        return v.is_number() ? OkStatus() : Wrong(at, "a number", v);
      case Kind::kBool:
        return v.is_boolean() ? OkStatus() : Wrong(at, "true or false", v);
      case Kind::kIndex:
        return IsIndex(v) ? OkStatus() : Wrong(at, "an index (an integer from 0 to 2^31 - 1)", v);
      case Kind::kSize:
        return IsSize(v) ? OkStatus() : Wrong(at, "a size (an integer from 0 to 2^53)", v);
      case Kind::kIndices:
      case Kind::kNumbers:
      case Kind::kStrings:
        if (!v.is_array()) return Wrong(at, "an array", v);
        for (std::size_t i = 0; i < v.size(); ++i) {
          const json& e = v[i];
          const std::string ai = at + "[" + std::to_string(i) + "]";
          if (r.kind == Kind::kIndices && !IsIndex(e)) return Wrong(ai, "a non-negative integer", e);
          if (r.kind == Kind::kNumbers && !e.is_number()) return Wrong(ai, "a number", e);
          if (r.kind == Kind::kStrings && !e.is_string()) return Wrong(ai, "a string", e);
        }
        return OkStatus();
      case Kind::kObject:
        return Object(v, r.schema, at);
      case Kind::kObjects:
        if (!v.is_array()) return Wrong(at, "an array", v);
        for (std::size_t i = 0; i < v.size(); ++i)
          REGARD_RETURN_IF_ERROR(Object(v[i], r.schema, at + "[" + std::to_string(i) + "]"));
        return OkStatus();
      case Kind::kIndexMap:
        return IndexMap(v, at);
    }
    return OkStatus();
  }
  Status IndexMap(const json& v, const std::string& at) const {
    if (!v.is_object()) return Wrong(at, "an object", v);
    for (const auto& [key, value] : v.items())
      if (!IsIndex(value)) return Wrong(at + "." + key, "an accessor index", value);
    return OkStatus();
  }
  Status Wrong(const std::string& at, const char* expected, const json& v) const {
    return InvalidArgument(file_ + ": " + at + ": expected " + expected + ", found " + Found(v));
  }
  std::string file_;
};

}  // namespace

Status CheckGltfSchema(const json& doc, const std::string& file) {
  return Checker(file).Object(doc, "root", "");
}

}  // namespace regard::scene
