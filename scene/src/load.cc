// glTF loading: tinygltf parses the file; everything it leaves unchecked (accessor bounds, index
// ranges, finite values, the node hierarchy, animation keys) is checked here, and each error names
// the file and the glTF object.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "document.h"
#include "regard/scene/scene.h"
#include "names.h"
#include "preflight.h"
#include "regard/core/files.h"

namespace regard::scene {
namespace {

std::string Quote(const std::string& s) { return s.empty() ? "" : " '" + Excerpt(s, 80) + "'"; }

// The image formats a glTF 2.0 file may hold (the core spec's PNG and JPEG; WebP and KTX2 through
// extensions), by their first bytes.
const char* ImageFormat(const unsigned char* b, int size) {
  auto starts = [&](const char* magic, int n, int at = 0) {
    return size >= at + n && std::memcmp(b + at, magic, static_cast<std::size_t>(n)) == 0;
  };
  if (starts("\x89PNG\r\n\x1a\n", 8)) return "PNG";
  if (starts("\xff\xd8\xff", 3)) return "JPEG";
  if (starts("RIFF", 4) && starts("WEBP", 4, 8)) return "WebP";
  if (starts("\xabKTX 20\xbb\r\n\x1a\n", 12)) return "KTX2";
  return nullptr;
}

// Keeps image bytes as they are in the file (no decoding), if they are an image: anything else
// (a text file named as a texture, say) is refused, never carried into the GLBs regard writes.
bool KeepImageBytes(tinygltf::Image* image, const int index, std::string* err, std::string*, int, int,
                    const unsigned char* bytes, int size, void*) {
  if (!ImageFormat(bytes, size)) {
    if (err)
      *err += "image " + std::to_string(index) + Quote(image->name) + " (" + std::to_string(size) +
              " bytes) is not a PNG, JPEG, WebP or KTX2 image; refused\n";
    return false;
  }
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

// tinygltf's file callbacks, held to the files the preflight resolved inside the allowed folders:
// nothing else is opened (not the working folder tinygltf also searches, not a path it expands).
bool AllowedFileExists(const std::string& path, void* user) {
  return static_cast<const internal::Preflight*>(user)->files.count(path) > 0;
}
std::string NoExpansion(const std::string& path, void*) { return path; }
bool ReadAllowedFile(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  const auto& files = static_cast<const internal::Preflight*>(user)->files;
  auto it = files.find(path);
  if (it == files.end()) {
    if (err) *err = "not a file this scene may read";
    return false;
  }
  auto bytes = ReadWholeFile(it->second, std::uint64_t{1} << 32);
  if (!bytes.ok()) {
    if (err) *err = bytes.status().message();
    return false;
  }
  out->assign(bytes->begin(), bytes->end());
  return true;
}
bool NoWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "the loader writes no files";
  return false;
}

class Reader {
 public:
  // `real_bytes`: the file's and its buffers' bytes. Memory that no byte of the file backs (the
  // zeros of a sparse accessor without a bufferView, morph targets without positions) may add up
  // to at most kUnbackedPerByte times that, plus kUnbackedFloor, so that a few declared counts in a
  // small file cannot claim gigabytes.
  static constexpr std::uint64_t kUnbackedPerByte = 16, kUnbackedFloor = std::uint64_t{64} << 20;
  Reader(const tinygltf::Model& m, std::string file, std::uint64_t real_bytes)
      : m_(m), file_(std::move(file)), unbacked_left_(kUnbackedPerByte * real_bytes + kUnbackedFloor) {}

  Status Error(const std::string& what) const { return InvalidArgument(file_ + ": " + what); }

  // Takes `bytes` from the budget of unbacked memory, or says what asked for too much.
  Status ChargeUnbacked(std::uint64_t bytes, const std::string& what) const {
    if (bytes > unbacked_left_)
      return Error(what + ": needs " + std::to_string(bytes >> 20) + " MB that no data in the file backs " +
                   "(a count far beyond the file's " + std::to_string(unbacked_left_ >> 20) +
                   " MB of room); refused");
    unbacked_left_ -= bytes;
    return OkStatus();
  }

  // Reads accessor `index` as doubles, `*components` per element (normalized integers mapped as
  // glTF says); checks every byte range against its buffer view and buffer.
  Status Read(int index, const std::string& what, std::vector<double>* out, int* components) const {
    if (index < 0 || index >= static_cast<int>(m_.accessors.size()))
      return Error(what + ": accessor " + std::to_string(index) + " does not exist (the file has " +
                   std::to_string(m_.accessors.size()) + ")");
    const tinygltf::Accessor& a = m_.accessors[index];
    const std::string name = what + " (accessor " + std::to_string(index) + Quote(a.name) + ")";
    const int nc = tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(a.type));
    const int cs = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(a.componentType));
    if (nc <= 0 || cs <= 0) return Error(name + ": unknown type or component type");
    *components = nc;
    if (a.bufferView >= 0) {
      REGARD_ASSIGN_OR_RETURN(const Span span, CheckView(a.bufferView, a.byteOffset, a.count, nc, a.componentType, name));
      out->assign(a.count * static_cast<std::size_t>(nc), 0.0);
      ReadView(span, a.count, nc, a.componentType, a.normalized, out->data());
    } else if (!a.sparse.isSparse) {
      return Error(name + ": has neither a bufferView nor sparse values");
    } else {
      REGARD_RETURN_IF_ERROR(ChargeUnbacked(a.count * sizeof(double) * static_cast<std::uint64_t>(nc), name));
      out->assign(a.count * static_cast<std::size_t>(nc), 0.0);
    }
    if (a.sparse.isSparse) {
      const auto& s = a.sparse;
      if (s.count < 0 || static_cast<std::size_t>(s.count) > a.count)
        return Error(name + ": sparse count " + std::to_string(s.count) + " exceeds the accessor's " +
                     std::to_string(a.count));
      const auto n = static_cast<std::size_t>(s.count);
      const auto io = static_cast<std::size_t>(s.indices.byteOffset), vo = static_cast<std::size_t>(s.values.byteOffset);
      REGARD_ASSIGN_OR_RETURN(const Span is,
                              CheckView(s.indices.bufferView, io, n, 1, s.indices.componentType, name + " sparse indices"));
      REGARD_ASSIGN_OR_RETURN(const Span vs, CheckView(s.values.bufferView, vo, n, nc, a.componentType, name + " sparse values"));
      std::vector<double> idx(n), val(n * static_cast<std::size_t>(nc));
      ReadView(is, n, 1, s.indices.componentType, false, idx.data());
      ReadView(vs, n, nc, a.componentType, a.normalized, val.data());
      for (std::size_t k = 0; k < n; ++k) {
        if (!(idx[k] >= 0 && idx[k] < static_cast<double>(a.count)))
          return Error(name + ": sparse index " + std::to_string(idx[k]) + " out of range");
        std::copy_n(val.data() + k * nc, nc, out->data() + static_cast<std::size_t>(idx[k]) * nc);
      }
    }
    return OkStatus();
  }

  // Reads floats of exactly `want` components per element; non-finite values are an error.
  Status ReadFloats(int index, int want, const std::string& what, std::vector<float>* out,
                    std::size_t* count) const {
    std::vector<double> d;
    int nc = 0;
    REGARD_RETURN_IF_ERROR(Read(index, what, &d, &nc));
    if (nc != want)
      return Error(what + " (accessor " + std::to_string(index) + "): expected " + std::to_string(want) +
                   " components per element, found " + std::to_string(nc));
    out->resize(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!std::isfinite(d[i]))
        return Error(what + " (accessor " + std::to_string(index) + "): element " + std::to_string(i / want) +
                     " is not finite (" + std::to_string(d[i]) + ")");
      (*out)[i] = static_cast<float>(d[i]);
    }
    *count = d.size() / static_cast<std::size_t>(want);
    return OkStatus();
  }

 private:
  // Where CheckView found the elements: the first one's bytes, the step between elements and the
  // size of a component.
  struct Span {
    const unsigned char* base;
    std::size_t stride;
    int component_bytes;
  };

  // The span of `count` elements of `nc` components of `type` at `offset` in bufferView
  // `view_index`, if they lie within it and its buffer: checked before anything is allocated for them.
  Result<Span> CheckView(int view_index, std::size_t offset, std::size_t count, int nc, int type,
                         const std::string& name) const {
    if (view_index < 0 || view_index >= static_cast<int>(m_.bufferViews.size()))
      return Error(name + ": bufferView " + std::to_string(view_index) + " does not exist");
    const tinygltf::BufferView& v = m_.bufferViews[view_index];
    if (v.buffer < 0 || v.buffer >= static_cast<int>(m_.buffers.size()))
      return Error(name + ": bufferView " + std::to_string(view_index) + " names buffer " +
                   std::to_string(v.buffer) + ", which does not exist");
    const std::vector<unsigned char>& b = m_.buffers[v.buffer].data;
    if (v.byteOffset > b.size() || v.byteLength > b.size() - v.byteOffset)
      return Error(name + ": bufferView " + std::to_string(view_index) + " (bytes " +
                   std::to_string(v.byteOffset) + " + " + std::to_string(v.byteLength) +
                   ") runs past its buffer of " + std::to_string(b.size()) +
                   " bytes (is the .bin missing or cut?)");
    const int cs = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(type));
    if (cs <= 0) return Error(name + ": unknown component type " + std::to_string(type));
    const std::size_t elem = static_cast<std::size_t>(cs) * nc;
    const std::size_t stride = v.byteStride ? static_cast<std::size_t>(v.byteStride) : elem;
    if (stride < elem)
      return Error(name + ": byteStride " + std::to_string(stride) + " is shorter than an element");
    if (count > 0 && (offset > v.byteLength || elem > v.byteLength - offset ||
                      (count - 1) > (v.byteLength - offset - elem) / stride))
      return Error(name + ": " + std::to_string(count) + " elements at offset " + std::to_string(offset) +
                   " run past bufferView " + std::to_string(view_index) + " (" +
                   std::to_string(v.byteLength) + " bytes)");
    return Span{b.data() + v.byteOffset + offset, stride, cs};
  }

  // Reads the elements of a span CheckView returned.
  static void ReadView(const Span& span, std::size_t count, int nc, int type, bool normalized, double* out) {
    for (std::size_t i = 0; i < count; ++i)
      for (int c = 0; c < nc; ++c)
        out[i * nc + c] = Component(span.base + i * span.stride + c * span.component_bytes, type, normalized);
  }

  template <typename T>
  static T Load(const unsigned char* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  static double Component(const unsigned char* p, int type, bool normalized) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_BYTE: {
        const double v = Load<std::int8_t>(p);
        return normalized ? std::max(v / 127.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
        const double v = Load<std::uint8_t>(p);
        return normalized ? v / 255.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_SHORT: {
        const double v = Load<std::int16_t>(p);
        return normalized ? std::max(v / 32767.0, -1.0) : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        const double v = Load<std::uint16_t>(p);
        return normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        return Load<std::uint32_t>(p);
      case TINYGLTF_COMPONENT_TYPE_INT:
        return Load<std::int32_t>(p);
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
        return Load<float>(p);
      case TINYGLTF_COMPONENT_TYPE_DOUBLE:
        return Load<double>(p);
      default:
        return std::numeric_limits<double>::quiet_NaN();
    }
  }

  const tinygltf::Model& m_;
  std::string file_;
  mutable std::uint64_t unbacked_left_;
};

const char* ModeName(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS:
      return "POINTS";
    case TINYGLTF_MODE_LINE:
      return "LINES";
    case TINYGLTF_MODE_LINE_LOOP:
      return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP:
      return "LINE_STRIP";
    default:
      return "unknown";
  }
}

Status LoadMesh(const Reader& r, const tinygltf::Model& m, int index, Mesh* out,
                std::vector<std::string>* warnings) {
  const tinygltf::Mesh& gm = m.meshes[index];
  out->name = gm.name.empty() ? "mesh " + std::to_string(index) : gm.name;
  const std::string label = "mesh " + std::to_string(index) + Quote(gm.name);
  bool any_uv[2] = {false, false};
  std::size_t targets = std::string::npos;
  for (std::size_t p = 0; p < gm.primitives.size(); ++p) {
    const tinygltf::Primitive& gp = gm.primitives[p];
    const std::string where = label + " primitive " + std::to_string(p);
    if (gp.mode != TINYGLTF_MODE_TRIANGLES && gp.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        gp.mode != TINYGLTF_MODE_TRIANGLE_FAN) {
      warnings->push_back(where + ": mode " + ModeName(gp.mode) + " (" + std::to_string(gp.mode) +
                          ") has no surface to look at; left out (regard uses triangles, strips and fans)");
      continue;
    }
    auto pos = gp.attributes.find("POSITION");
    if (pos == gp.attributes.end()) return r.Error(where + ": has no POSITION attribute");
    std::vector<float> xyz;
    std::size_t n = 0;
    REGARD_RETURN_IF_ERROR(r.ReadFloats(pos->second, 3, where + " POSITION", &xyz, &n));
    const auto base = static_cast<std::uint32_t>(out->positions.size());
    for (std::size_t i = 0; i < n; ++i)
      out->positions.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);

    Primitive prim;
    prim.material = gp.material;
    if (gp.material >= static_cast<int>(m.materials.size()))
      return r.Error(where + ": material " + std::to_string(gp.material) + " does not exist");
    for (int set = 0; set < 2; ++set) {
      auto tc = gp.attributes.find("TEXCOORD_" + std::to_string(set));
      std::vector<Vec2f>& uv = out->uv[set];
      if (tc == gp.attributes.end()) {
        if (any_uv[set]) uv.resize(out->positions.size(), kNaN2f);
        continue;
      }
      std::vector<float> st;
      std::size_t k = 0;
      REGARD_RETURN_IF_ERROR(
          r.ReadFloats(tc->second, 2, where + " TEXCOORD_" + std::to_string(set), &st, &k));
      if (k != n)
        return r.Error(where + " TEXCOORD_" + std::to_string(set) + ": " + std::to_string(k) +
                       " elements, POSITION has " + std::to_string(n));
      if (!any_uv[set]) uv.assign(base, kNaN2f);
      any_uv[set] = prim.has_uv[set] = true;
      for (std::size_t i = 0; i < k; ++i) uv.emplace_back(st[2 * i], st[2 * i + 1]);
    }
    // Skinning attributes.
    auto joints = gp.attributes.find("JOINTS_0"), weights = gp.attributes.find("WEIGHTS_0");
    if (joints != gp.attributes.end() && weights != gp.attributes.end()) {
      std::vector<double> j, w;
      int jc = 0, wc = 0;
      REGARD_RETURN_IF_ERROR(r.Read(joints->second, where + " JOINTS_0", &j, &jc));
      REGARD_RETURN_IF_ERROR(r.Read(weights->second, where + " WEIGHTS_0", &w, &wc));
      if (jc != 4 || wc != 4 || j.size() != 4 * n || w.size() != 4 * n)
        return r.Error(where + ": JOINTS_0 and WEIGHTS_0 must be VEC4 with one element per vertex");
      out->joints.resize(base, glm::u16vec4(0));
      out->weights.resize(base, Vec4f(0));
      for (std::size_t i = 0; i < n; ++i) {
        out->joints.emplace_back(j[4 * i], j[4 * i + 1], j[4 * i + 2], j[4 * i + 3]);
        out->weights.emplace_back(w[4 * i], w[4 * i + 1], w[4 * i + 2], w[4 * i + 3]);
      }
    } else if (!out->joints.empty()) {
      out->joints.resize(out->positions.size(), glm::u16vec4(0));
      out->weights.resize(out->positions.size(), Vec4f(0));
    }
    // Morph targets (positions only).
    if (targets == std::string::npos) {
      targets = gp.targets.size();
      out->morph_deltas.assign(targets, {});
    } else if (gp.targets.size() != targets) {
      return r.Error(where + ": " + std::to_string(gp.targets.size()) + " morph targets, primitive 0 has " +
                     std::to_string(targets) + " (glTF requires the same number)");
    }
    REGARD_RETURN_IF_ERROR(r.ChargeUnbacked(targets * n * sizeof(Vec3f), where + " morph targets"));
    for (std::size_t t = 0; t < targets; ++t) {
      std::vector<Vec3f>& d = out->morph_deltas[t];
      d.resize(base, Vec3f(0));
      auto tp = gp.targets[t].find("POSITION");
      if (tp == gp.targets[t].end()) {
        d.resize(base + n, Vec3f(0));
        continue;
      }
      std::vector<float> dv;
      std::size_t k = 0;
      REGARD_RETURN_IF_ERROR(
          r.ReadFloats(tp->second, 3, where + " target " + std::to_string(t) + " POSITION", &dv, &k));
      if (k != n)
        return r.Error(where + " target " + std::to_string(t) + ": POSITION count differs from the mesh's");
      for (std::size_t i = 0; i < k; ++i) d.emplace_back(dv[3 * i], dv[3 * i + 1], dv[3 * i + 2]);
    }
    // Indices, then triangles.
    std::vector<std::uint32_t> idx;
    if (gp.indices >= 0) {
      std::vector<double> d;
      int nc = 0;
      REGARD_RETURN_IF_ERROR(r.Read(gp.indices, where + " indices", &d, &nc));
      if (nc != 1) return r.Error(where + " indices: expected SCALAR");
      idx.resize(d.size());
      for (std::size_t i = 0; i < d.size(); ++i) {
        if (!(d[i] >= 0 && d[i] < static_cast<double>(n)))
          return r.Error(where + " indices (accessor " + std::to_string(gp.indices) + "): index " +
                         std::to_string(static_cast<long long>(d[i])) + " at element " + std::to_string(i) +
                         " is out of range (the primitive has " + std::to_string(n) + " vertices)");
        idx[i] = static_cast<std::uint32_t>(d[i]);
      }
    } else {
      idx.resize(n);
      for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
    }
    prim.first_triangle = static_cast<std::uint32_t>(out->indices.size() / 3);
    auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
      out->indices.push_back(base + a), out->indices.push_back(base + b), out->indices.push_back(base + c);
    };
    if (gp.mode == TINYGLTF_MODE_TRIANGLES) {
      if (idx.size() % 3 != 0)
        warnings->push_back(where + ": " + std::to_string(idx.size()) +
                            " indices are not a multiple of 3; the last ones are left out");
      for (std::size_t i = 0; i + 2 < idx.size(); i += 3) tri(idx[i], idx[i + 1], idx[i + 2]);
    } else if (gp.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (std::size_t i = 0; i + 2 < idx.size(); ++i)
        if (i % 2 == 0) {
          tri(idx[i], idx[i + 1], idx[i + 2]);
        } else {
          tri(idx[i + 1], idx[i], idx[i + 2]);
        }
    } else {  // fan
      for (std::size_t i = 1; i + 1 < idx.size(); ++i) tri(idx[i], idx[i + 1], idx[0]);
    }
    prim.triangle_count = static_cast<std::uint32_t>(out->indices.size() / 3) - prim.first_triangle;
    out->primitives.push_back(prim);
  }
  for (int set = 0; set < 2; ++set)
    if (any_uv[set]) out->uv[set].resize(out->positions.size(), kNaN2f);
  if (targets != std::string::npos && targets > 0) {
    out->morph_weights.assign(targets, 0.0f);
    for (std::size_t t = 0; t < targets && t < gm.weights.size(); ++t)
      out->morph_weights[t] = static_cast<float>(gm.weights[t]);
  }
  return OkStatus();
}

Status LoadAnimation(const Reader& r, const tinygltf::Model& m, const Scene& s, int index, Animation* out) {
  const tinygltf::Animation& ga = m.animations[index];
  out->name = ga.name.empty() ? "animation " + std::to_string(index) : ga.name;
  const std::string label = "animation " + std::to_string(index) + Quote(ga.name);
  for (std::size_t c = 0; c < ga.channels.size(); ++c) {
    const tinygltf::AnimationChannel& gc = ga.channels[c];
    const std::string where = label + " channel " + std::to_string(c);
    if (gc.target_node < 0 || gc.target_node >= static_cast<int>(s.nodes.size()))
      return r.Error(where + ": target node " + std::to_string(gc.target_node) + " does not exist");
    if (gc.sampler < 0 || gc.sampler >= static_cast<int>(ga.samplers.size()))
      return r.Error(where + ": sampler " + std::to_string(gc.sampler) + " does not exist");
    const tinygltf::AnimationSampler& gs = ga.samplers[gc.sampler];
    Channel ch;
    ch.node = gc.target_node;
    if (gc.target_path == "translation") {
      ch.path = AnimatedPath::kTranslation, ch.components = 3;
    } else if (gc.target_path == "rotation") {
      ch.path = AnimatedPath::kRotation, ch.components = 4;
    } else if (gc.target_path == "scale") {
      ch.path = AnimatedPath::kScale, ch.components = 3;
    } else if (gc.target_path == "weights") {
      ch.path = AnimatedPath::kWeights;
      const int mesh = s.nodes[ch.node].mesh;
      if (mesh < 0 || s.meshes[mesh].morph_weights.empty())
        return r.Error(where + ": animates the morph weights of node " + std::to_string(ch.node) +
                       ", which has no morph targets");
      ch.components = static_cast<int>(s.meshes[mesh].morph_weights.size());
    } else {
      return r.Error(where + ": unknown target path '" + gc.target_path +
                     "' (expected translation, rotation, scale or weights)");
    }
    ch.interpolation = gs.interpolation == "STEP"          ? Interpolation::kStep
                       : gs.interpolation == "CUBICSPLINE" ? Interpolation::kCubicSpline
                                                           : Interpolation::kLinear;
    std::size_t keys = 0, values = 0;
    REGARD_RETURN_IF_ERROR(r.ReadFloats(gs.input, 1, where + " input", &ch.times, &keys));
    std::vector<double> v;
    int nc = 0;
    REGARD_RETURN_IF_ERROR(r.Read(gs.output, where + " output", &v, &nc));
    values = v.size();
    const std::size_t per_key =
        static_cast<std::size_t>(ch.components) * (ch.interpolation == Interpolation::kCubicSpline ? 3 : 1);
    if (keys == 0 || values != keys * per_key)
      return r.Error(where + ": " + std::to_string(keys) + " key times but " + std::to_string(values) +
                     " output values (expected " + std::to_string(keys * per_key) + ")");
    for (std::size_t k = 1; k < keys; ++k)
      if (!(ch.times[k] > ch.times[k - 1]))
        return r.Error(where + " input: key times must increase (key " + std::to_string(k) + ")");
    ch.values.resize(values);
    for (std::size_t i = 0; i < values; ++i) {
      if (!std::isfinite(v[i]))
        return r.Error(where + " output: value " + std::to_string(i) + " is not finite");
      ch.values[i] = static_cast<float>(v[i]);
    }
    out->duration_s = std::max(out->duration_s, static_cast<double>(ch.times.back()));
    out->channels.push_back(std::move(ch));
  }
  return OkStatus();
}

// No node is its own ancestor: one walk up from each node, stopping at nodes already settled, so
// the whole check is linear in the nodes (a 100,000-deep chain included).
Status CheckAcyclic(const Reader& r, const tinygltf::Model& m, const Scene& s) {
  const int n = static_cast<int>(s.nodes.size());
  std::vector<int> walk(static_cast<std::size_t>(n), 0);  // 0: unseen; i + 1: on node i's walk; -1: settled
  for (int i = 0; i < n; ++i) {
    int p = i;
    while (p >= 0 && walk[p] == 0) walk[p] = i + 1, p = s.nodes[p].parent;
    if (p >= 0 && walk[p] == i + 1)
      return r.Error("node " + std::to_string(p) + Quote(m.nodes[p].name) +
                     " is its own ancestor (the hierarchy has a cycle)");
    for (p = i; p >= 0 && walk[p] == i + 1; p = s.nodes[p].parent) walk[p] = -1;
  }
  return OkStatus();
}

// The default scene's (or scene 0's) root nodes, each listed once.
Status ReadRoots(const Reader& r, const tinygltf::Model& m, Scene* s) {
  const int n = static_cast<int>(s->nodes.size());
  const int scene_index = m.defaultScene >= 0 ? m.defaultScene : (m.scenes.empty() ? -1 : 0);
  if (scene_index >= static_cast<int>(m.scenes.size()))
    return r.Error("scene " + std::to_string(scene_index) + " does not exist");
  if (scene_index < 0) {
    for (int i = 0; i < n; ++i)
      if (s->nodes[i].parent < 0) s->roots.push_back(i);
    if (n > 0) s->warnings.push_back("the file has no scene; every node without a parent is taken as a root");
    return OkStatus();
  }
  std::vector<char> listed(static_cast<std::size_t>(n), 0);
  const std::string label = "scene " + std::to_string(scene_index);
  for (int root : m.scenes[scene_index].nodes) {
    if (root < 0 || root >= n) return r.Error(label + ": node " + std::to_string(root) + " does not exist");
    if (s->nodes[root].parent >= 0)
      return r.Error(label + ": node " + std::to_string(root) + " is listed as a root but has a parent");
    if (listed[root])
      return r.Error(label + ": lists node " + std::to_string(root) + Quote(m.nodes[root].name) +
                     " more than once (its triangles would count twice)");
    listed[root] = 1;
    s->roots.push_back(root);
  }
  return OkStatus();
}

// A node's name in quotes for a warning's list, at most 60 characters of it.
std::string QuotedName(const std::string& name) {
  std::string q = "'";
  q += Excerpt(name, 60);
  q += '\'';
  return q;
}

// Nodes outside the scene's tree are not part of the scene: their meshes are dropped (with a
// warning), so that every command sees the same surfaces `regard scene` counts.
void LeaveOutUnreachable(Scene* s) {
  std::vector<char> reached(s->nodes.size(), 0);
  std::vector<int> stack(s->roots.begin(), s->roots.end());
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    reached[i] = 1;
    stack.insert(stack.end(), s->nodes[i].children.begin(), s->nodes[i].children.end());
  }
  std::vector<std::string> dropped;
  for (std::size_t i = 0; i < s->nodes.size(); ++i) {
    Node& node = s->nodes[i];
    if (reached[i] || node.mesh < 0) continue;
    dropped.push_back(QuotedName(node.name));
    node.mesh = -1;
  }
  if (!dropped.empty())
    s->warnings.push_back(std::to_string(dropped.size()) + " node(s) with a mesh are not in the scene's node tree " +
                          "and are left out: " + internal::FirstNames(dropped));
}

// Warns of what cannot be looked at though it is in the file: nodes scaled to nothing.
void WarnDegenerate(Scene* s) {
  std::vector<std::string> flat;
  for (const Node& node : s->nodes)
    if (node.mesh >= 0 && (node.scale.x == 0 || node.scale.y == 0 || node.scale.z == 0))
      flat.push_back(QuotedName(node.name));
  if (!flat.empty())
    s->warnings.push_back(std::to_string(flat.size()) + " node(s) with a mesh are scaled to 0 along an axis (no " +
                          "area to look at unless an animation scales them up): " + internal::FirstNames(flat));
}

}  // namespace

bool Mesh::HasUv(int set) const {
  if (primitives.empty()) return false;
  for (const Primitive& p : primitives)
    if (!p.has_uv[set]) return false;
  return true;
}

int Scene::FindNode(const std::string& name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

std::size_t Scene::triangle_count() const {
  std::size_t n = 0;
  std::vector<int> stack(roots.begin(), roots.end());
  while (!stack.empty()) {
    const Node& node = nodes[stack.back()];
    stack.pop_back();
    if (node.mesh >= 0) n += meshes[node.mesh].triangle_count();
    stack.insert(stack.end(), node.children.begin(), node.children.end());
  }
  return n;
}

Mat4d LocalMatrix(const Vec3d& t, const Quatd& r, const Vec3d& s) {
  Mat4d m = glm::mat4_cast(r);
  m[0] *= s.x, m[1] *= s.y, m[2] *= s.z;
  m[3] = glm::dvec4(t, 1.0);
  return m;
}

Result<Scene> LoadScene(const std::string& path, const LoadOptions& options) {
  std::vector<std::filesystem::path> folders(options.resource_folders.begin(), options.resource_folders.end());
  REGARD_ASSIGN_OR_RETURN(internal::Preflight pre, internal::PreflightGltf(path, folders));
  auto doc = std::make_shared<Document>();
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&KeepImageBytes, nullptr);
  loader.SetFsCallbacks({&AllowedFileExists, &NoExpansion, &ReadAllowedFile, &NoWrite, &pre});
  std::string err, warn;
  const bool ok =
      pre.binary ? loader.LoadBinaryFromMemory(&doc->model, &err, &warn,
                                               reinterpret_cast<const unsigned char*>(pre.bytes.data()),
                                               static_cast<unsigned int>(pre.bytes.size()), pre.base_dir)
                 : loader.LoadASCIIFromString(&doc->model, &err, &warn, pre.bytes.data(),
                                              static_cast<unsigned int>(pre.bytes.size()), pre.base_dir);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    return InvalidArgument(path + ": not a readable glTF 2.0 file: " + Excerpt(err.empty() ? warn : err, 400));
  }
  pre.bytes = std::string();  // tinygltf holds its own copy of what it needs
  const tinygltf::Model& m = doc->model;
  Reader r(m, path, pre.real_bytes);
  Scene s;
  s.source_file = path;
  s.warnings = std::move(pre.warnings);
  for (const auto& [uri, file] : pre.files) s.external_files.push_back(file.string());
  std::sort(s.external_files.begin(), s.external_files.end());
  s.external_files.erase(std::unique(s.external_files.begin(), s.external_files.end()), s.external_files.end());
  if (!warn.empty()) s.warnings.push_back(Excerpt(warn, 400));

  s.materials.resize(m.materials.size());
  for (std::size_t i = 0; i < m.materials.size(); ++i) {
    s.materials[i].name = m.materials[i].name;
    s.materials[i].base_color_texture = m.materials[i].pbrMetallicRoughness.baseColorTexture.index;
    const tinygltf::Material& gm = m.materials[i];
    s.materials[i].base_color_uv = gm.pbrMetallicRoughness.baseColorTexture.texCoord == 1 ? 1 : 0;
    const std::vector<double>& c = gm.pbrMetallicRoughness.baseColorFactor;
    if (c.size() == 4)
      s.materials[i].base_color = Vec4f(static_cast<float>(c[0]), static_cast<float>(c[1]),
                                        static_cast<float>(c[2]), static_cast<float>(c[3]));
    bool clear = gm.alphaMode == "BLEND" && c.size() == 4 && c[3] <= 0.5;
    if (auto t = gm.extensions.find("KHR_materials_transmission"); t != gm.extensions.end()) {
      const tinygltf::Value& f = t->second.Get("transmissionFactor");
      clear = clear || (f.IsNumber() && f.GetNumberAsDouble() > 0);
    }
    s.materials[i].see_through = clear;
    s.materials[i].double_sided = gm.doubleSided;
  }
  s.meshes.resize(m.meshes.size());
  for (std::size_t i = 0; i < m.meshes.size(); ++i)
    REGARD_RETURN_IF_ERROR(LoadMesh(r, m, static_cast<int>(i), &s.meshes[i], &s.warnings));

  const int n = static_cast<int>(m.nodes.size());
  s.nodes.resize(m.nodes.size());
  for (int i = 0; i < n; ++i) {
    const tinygltf::Node& g = m.nodes[i];
    Node& node = s.nodes[i];
    const std::string label = "node " + std::to_string(i) + Quote(g.name);
    node.name = g.name.empty() ? "node " + std::to_string(i) : g.name;
    node.mesh = g.mesh;
    node.skin = g.skin;
    if (g.mesh >= static_cast<int>(s.meshes.size()))
      return r.Error(label + ": mesh " + std::to_string(g.mesh) + " does not exist");
    if (g.skin >= static_cast<int>(m.skins.size()))
      return r.Error(label + ": skin " + std::to_string(g.skin) + " does not exist");
    if (g.matrix.size() == 16) {
      Mat4d mat;
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) mat[c][k] = g.matrix[4 * c + k];
      node.translation = Vec3d(mat[3]);
      node.scale = {glm::length(Vec3d(mat[0])), glm::length(Vec3d(mat[1])), glm::length(Vec3d(mat[2]))};
      if (glm::determinant(glm::dmat3(mat)) < 0) node.scale.x = -node.scale.x;
      if (!(node.scale.x != 0 && node.scale.y != 0 && node.scale.z != 0) ||
          !std::isfinite(node.scale.x + node.scale.y + node.scale.z + node.translation.x +
                         node.translation.y + node.translation.z))
        return r.Error(label + ": matrix is singular or not finite");
      const glm::dmat3 rot{Vec3d(mat[0]) / node.scale.x, Vec3d(mat[1]) / node.scale.y,
                           Vec3d(mat[2]) / node.scale.z};
      node.rotation = glm::normalize(glm::quat_cast(rot));
    } else {
      if (g.translation.size() == 3)
        node.translation = {g.translation[0], g.translation[1], g.translation[2]};
      if (g.rotation.size() == 4)
        node.rotation = glm::normalize(Quatd(g.rotation[3], g.rotation[0], g.rotation[1], g.rotation[2]));
      if (g.scale.size() == 3) node.scale = {g.scale[0], g.scale[1], g.scale[2]};
      const double sum = node.translation.x + node.translation.y + node.translation.z + node.rotation.w +
                         node.rotation.x + node.rotation.y + node.rotation.z + node.scale.x + node.scale.y +
                         node.scale.z;
      if (!std::isfinite(sum)) return r.Error(label + ": translation, rotation or scale is not finite");
    }
    for (double w : g.weights) node.morph_weights.push_back(static_cast<float>(w));
    for (int c : g.children) {
      if (c < 0 || c >= n) return r.Error(label + ": child " + std::to_string(c) + " does not exist");
      if (c == i) return r.Error(label + ": lists itself as its child");
      if (s.nodes[c].parent >= 0 && s.nodes[c].parent != i)
        return r.Error(label + ": child " + std::to_string(c) + " already has parent " +
                       std::to_string(s.nodes[c].parent) + " (glTF nodes form a tree)");
      s.nodes[c].parent = i;
      node.children.push_back(c);
    }
  }
  REGARD_RETURN_IF_ERROR(CheckAcyclic(r, m, s));
  REGARD_RETURN_IF_ERROR(ReadRoots(r, m, &s));
  LeaveOutUnreachable(&s);
  WarnDegenerate(&s);

  s.skins.resize(m.skins.size());
  for (std::size_t i = 0; i < m.skins.size(); ++i) {
    const tinygltf::Skin& g = m.skins[i];
    const std::string label = "skin " + std::to_string(i) + Quote(g.name);
    Skin& skin = s.skins[i];
    skin.name = g.name;
    for (int j : g.joints) {
      if (j < 0 || j >= n) return r.Error(label + ": joint " + std::to_string(j) + " does not exist");
      skin.joints.push_back(j);
    }
    skin.inverse_bind.assign(skin.joints.size(), Mat4d(1.0));
    if (g.inverseBindMatrices >= 0) {
      std::vector<float> f;
      std::size_t k = 0;
      REGARD_RETURN_IF_ERROR(r.ReadFloats(g.inverseBindMatrices, 16, label + " inverseBindMatrices", &f, &k));
      if (k != skin.joints.size())
        return r.Error(label + ": " + std::to_string(k) + " inverse bind matrices for " +
                       std::to_string(skin.joints.size()) + " joints");
      for (std::size_t j = 0; j < k; ++j)
        for (int c = 0; c < 4; ++c)
          for (int e = 0; e < 4; ++e) skin.inverse_bind[j][c][e] = f[16 * j + 4 * c + e];
    }
  }
  for (int i = 0; i < n; ++i) {
    const Node& node = s.nodes[i];
    if (node.skin < 0 || node.mesh < 0) continue;
    const Mesh& mesh = s.meshes[node.mesh];
    for (const auto& j : mesh.joints)
      for (int k = 0; k < 4; ++k)
        if (j[k] >= s.skins[node.skin].joints.size())
          return r.Error("node " + std::to_string(i) + Quote(m.nodes[i].name) + ": mesh " +
                         std::to_string(node.mesh) + " names joint " + std::to_string(j[k]) + " but skin " +
                         std::to_string(node.skin) + " has " +
                         std::to_string(s.skins[node.skin].joints.size()));
  }

  s.animations.resize(m.animations.size());
  for (std::size_t i = 0; i < m.animations.size(); ++i)
    REGARD_RETURN_IF_ERROR(LoadAnimation(r, m, s, static_cast<int>(i), &s.animations[i]));
  s.document = std::move(doc);
  return s;
}

}  // namespace regard::scene
