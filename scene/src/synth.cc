#include "regard/scene/synth.h"

#include <stb_image_write.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <random>

#include "regard/core/random.h"
#include "regard/scene/shapes.h"
#include "regard/scene/state.h"

namespace regard::scene {
namespace {

// A mesh being built: positions, normals, one UV set, triangles.
struct Geometry {
  std::vector<Vec3f> p, n;
  std::vector<Vec2f> uv;
  std::vector<std::uint32_t> idx;
  std::size_t triangles() const { return idx.size() / 3; }
};

// A grid of nu × nv quads from `corner` along U and V (front side U × V), UVs from uv0 along
// uv_u and uv_v.
void AddGrid(Geometry* g, const Vec3d& corner, const Vec3d& U, const Vec3d& V, int nu, int nv,
             const Vec2d& uv0, const Vec2d& uv_u, const Vec2d& uv_v) {
  const auto base = static_cast<std::uint32_t>(g->p.size());
  const Vec3f normal(glm::normalize(glm::cross(U, V)));
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double a = static_cast<double>(i) / nu, b = static_cast<double>(j) / nv;
      g->p.emplace_back(corner + a * U + b * V);
      g->n.push_back(normal);
      g->uv.emplace_back(uv0 + a * uv_u + b * uv_v);
    }
  auto at = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i)
      g->idx.insert(g->idx.end(),
                    {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1)});
}

// A box w × h × d standing on y = 0, centred in x and z; n × n quads a face. The six faces are laid
// out in UV space at one density: front, right, back, left in a row above top and bottom, with
// gutters of 4% of the largest side between and around them.
Geometry Box(double w, double h, double d, int n) {
  const double g = 0.04 * std::max({w, h, d});
  const double W = 2 * w + 2 * d + 5 * g, H = h + d + 3 * g, s = 1.0 / std::max(W, H);
  Geometry out;
  const double row1 = (2 * g + d) * s, row0 = g * s;
  auto face = [&](const Vec3d& corner, const Vec3d& U, const Vec3d& V, double u0, double v0, double uw,
                  double vh) {
    AddGrid(&out, corner, U, V, n, n, {u0 * s, v0}, {uw * s, 0}, {0, vh * s});
  };
  const double x = w / 2, z = d / 2;
  face({-x, 0, z}, {w, 0, 0}, {0, h, 0}, g, row1, w, h);                   // front +z
  face({x, 0, z}, {0, 0, -d}, {0, h, 0}, 2 * g + w, row1, d, h);           // right +x
  face({x, 0, -z}, {-w, 0, 0}, {0, h, 0}, 3 * g + w + d, row1, w, h);      // back -z
  face({-x, 0, -z}, {0, 0, d}, {0, h, 0}, 4 * g + 2 * w + d, row1, d, h);  // left -x
  face({-x, h, z}, {w, 0, 0}, {0, 0, -d}, g, row0, w, d);                  // top +y
  face({-x, 0, -z}, {w, 0, 0}, {0, 0, d}, 2 * g + w, row0, w, d);          // bottom -y
  return out;
}

// A cylinder of radius r and height h standing on y = 0 around the y axis; `segments` around,
// `rings` up the side, caps as fans. UVs: the side unrolled above the two cap discs, one density.
Geometry Cylinder(double r, double h, int segments, int rings) {
  const double g = 0.04 * std::max(2 * kPi * r, h);
  const double W = std::max(2 * kPi * r, 4 * r + g) + 2 * g, H = h + 2 * r + 3 * g, s = 1.0 / std::max(W, H);
  Geometry out;
  // The side, from the back (φ = π) round: the seam faces away from the viewers.
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i <= segments; ++i) {
      const double phi = kPi + 2 * kPi * i / segments;
      out.p.emplace_back(r * std::sin(phi), h * j / rings, r * std::cos(phi));
      out.n.emplace_back(std::sin(phi), 0.0, std::cos(phi));
      out.uv.emplace_back((g + 2 * kPi * r * i / segments) * s, (2 * g + 2 * r + h * j / rings) * s);
    }
  auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (segments + 1) + i); };
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i)
      out.idx.insert(out.idx.end(),
                     {at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j), at(i + 1, j + 1), at(i, j + 1)});
  // Caps: the top faces +y, the bottom −y.
  for (int cap = 0; cap < 2; ++cap) {
    const double y = cap == 0 ? h : 0, cu = (cap == 0 ? g + r : 2 * g + 3 * r) * s, cv = (g + r) * s;
    const auto centre = static_cast<std::uint32_t>(out.p.size());
    out.p.emplace_back(0.0, y, 0.0);
    out.n.emplace_back(0.0, cap == 0 ? 1.0 : -1.0, 0.0);
    out.uv.emplace_back(cu, cv);
    for (int i = 0; i < segments; ++i) {
      const double phi = 2 * kPi * i / segments;
      out.p.emplace_back(r * std::sin(phi), y, r * std::cos(phi));
      out.n.emplace_back(0.0, cap == 0 ? 1.0 : -1.0, 0.0);
      out.uv.emplace_back(cu + r * s * std::sin(phi), cv + r * s * std::cos(phi));
    }
    for (int i = 0; i < segments; ++i) {
      const std::uint32_t a = centre + 1 + static_cast<std::uint32_t>(i),
                          b = centre + 1 + static_cast<std::uint32_t>((i + 1) % segments);
      if (cap == 0)
        out.idx.insert(out.idx.end(), {centre, a, b});
      else
        out.idx.insert(out.idx.end(), {centre, b, a});
    }
  }
  return out;
}

struct Kind {
  const char* name;
  bool cylinder;
  double w, h, d;  // box: width, height, depth; cylinder: w = d = diameter
};
constexpr Kind kKinds[] = {
    {"cereal", false, 0.19, 0.28, 0.07}, {"tea", false, 0.08, 0.13, 0.06},
    {"can", true, 0.066, 0.115, 0.066},  {"jar", true, 0.09, 0.12, 0.09},
    {"bottle", true, 0.08, 0.30, 0.08},
};
constexpr int kBrands = 3;

Geometry KindGeometry(const Kind& k, int detail) {
  if (!k.cylinder) return Box(k.w, k.h, k.d, detail);
  return Cylinder(k.w / 2, k.h, 8 * detail + 8, detail);
}

std::vector<unsigned char> EncodePng(const std::vector<unsigned char>& rgb, int w, int h) {
  std::vector<unsigned char> png;
  stbi_write_png_to_func(
      [](void* ctx, void* data, int size) {
        auto* out = static_cast<std::vector<unsigned char>*>(ctx);
        out->insert(out->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
      },
      &png, w, h, 3, rgb.data(), w * 3);
  return png;
}

// A label: a background colour, a band with stripes and a disc, per kind and brand.
std::vector<unsigned char> LabelPng(int kind, int brand, int res, std::uint64_t seed) {
  std::mt19937_64 g(seed * 1000003u + static_cast<std::uint64_t>(kind * 17 + brand));
  auto colour = [&] {
    return glm::dvec3(Uniform(g, 0.1, 0.95), Uniform(g, 0.1, 0.95), Uniform(g, 0.1, 0.95));
  };
  const glm::dvec3 bg = colour(), band = colour(), logo = colour();
  const double stripes = 3 + Below(g, 6), cx = Uniform(g, 0.3, 0.7), cy = Uniform(g, 0.55, 0.8);
  std::vector<unsigned char> rgb(static_cast<std::size_t>(res) * res * 3);
  for (int y = 0; y < res; ++y)
    for (int x = 0; x < res; ++x) {
      const double u = (x + 0.5) / res, v = (y + 0.5) / res;
      glm::dvec3 c = bg;
      if (v > 0.2 && v < 0.45) c = std::fmod(u * stripes, 1.0) < 0.5 ? band : 0.6 * band;
      if ((u - cx) * (u - cx) + (v - cy) * (v - cy) < 0.02) c = logo;
      for (int i = 0; i < 3; ++i)
        rgb[3 * (static_cast<std::size_t>(y) * res + x) + i] = static_cast<unsigned char>(255 * c[i]);
    }
  return EncodePng(rgb, res, res);
}

// A latitude-longitude grid on light grey, every 30° (the equator and the 0° meridian darker): the
// video sphere's stand-in picture, so that heat maps on it can be placed by eye.
std::vector<unsigned char> GridPng(int w, int h) {
  std::vector<unsigned char> rgb(static_cast<std::size_t>(w) * h * 3, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double az = 360.0 * (x + 0.5) / w, pol = 180.0 * (y + 0.5) / h;
      const double px = 360.0 / w, py = 180.0 / h;  // degrees per pixel
      const bool major = std::abs(pol - 90) < py || std::min(az, 360 - az) < px;
      const bool minor = std::fmod(az + px / 2, 30.0) < px || std::fmod(pol + py / 2, 30.0) < py;
      const unsigned char v = major ? 60 : minor ? 130 : 205;
      for (int i = 0; i < 3; ++i) rgb[3 * (static_cast<std::size_t>(y) * w + x) + i] = v;
    }
  return EncodePng(rgb, w, h);
}

// The glTF document being written.
class Writer {
 public:
  Writer() {
    m_.asset.version = "2.0";
    m_.asset.generator = "regard synth-scene";
    m_.buffers.emplace_back();
    m_.scenes.emplace_back();
    m_.defaultScene = 0;
  }

  int Material(const std::string& name, const std::vector<double>& rgba, int texture = -1,
               bool blend = false) {
    tinygltf::Material mat;
    mat.name = name;
    mat.pbrMetallicRoughness.baseColorFactor = rgba;
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 0.7;
    mat.pbrMetallicRoughness.baseColorTexture.index = texture;
    if (blend) mat.alphaMode = "BLEND";
    m_.materials.push_back(mat);
    return static_cast<int>(m_.materials.size()) - 1;
  }

  int Texture(const std::string& name, const std::vector<unsigned char>& png) {
    tinygltf::Image image;
    image.name = name;
    image.mimeType = "image/png";
    image.bufferView = View(png.data(), png.size(), -1);
    m_.images.push_back(image);
    tinygltf::Texture t;
    t.name = name;
    t.source = static_cast<int>(m_.images.size()) - 1;
    m_.textures.push_back(t);
    return static_cast<int>(m_.textures.size()) - 1;
  }

  // The accessors of one geometry (shared by every mesh that shows it).
  struct Accessors {
    int position, normal, uv, indices;
    std::size_t triangles;
  };
  Accessors Upload(const Geometry& g) {
    Accessors a{};
    Vec3f lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    for (const Vec3f& p : g.p) lo = glm::min(lo, p), hi = glm::max(hi, p);
    a.position = Accessor(View(g.p.data(), g.p.size() * sizeof(Vec3f), TINYGLTF_TARGET_ARRAY_BUFFER),
                          TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, g.p.size(), {lo.x, lo.y, lo.z},
                          {hi.x, hi.y, hi.z});
    a.normal = Accessor(View(g.n.data(), g.n.size() * sizeof(Vec3f), TINYGLTF_TARGET_ARRAY_BUFFER),
                        TINYGLTF_TYPE_VEC3, TINYGLTF_COMPONENT_TYPE_FLOAT, g.n.size());
    a.uv = Accessor(View(g.uv.data(), g.uv.size() * sizeof(Vec2f), TINYGLTF_TARGET_ARRAY_BUFFER),
                    TINYGLTF_TYPE_VEC2, TINYGLTF_COMPONENT_TYPE_FLOAT, g.uv.size());
    a.indices = Accessor(View(g.idx.data(), g.idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                         TINYGLTF_TYPE_SCALAR, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, g.idx.size());
    a.triangles = g.triangles();
    return a;
  }

  int Mesh(const std::string& name, const Accessors& a, int material) {
    tinygltf::Primitive p;
    p.attributes = {{"POSITION", a.position}, {"NORMAL", a.normal}, {"TEXCOORD_0", a.uv}};
    p.indices = a.indices;
    p.material = material;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(p);
    m_.meshes.push_back(mesh);
    mesh_triangles_.push_back(a.triangles);
    return static_cast<int>(m_.meshes.size()) - 1;
  }

  void Node(const std::string& name, int mesh, const Vec3d& t, double yaw = 0) {
    tinygltf::Node n;
    n.name = name;
    n.mesh = mesh;
    n.translation = {t.x, t.y, t.z};
    if (yaw != 0) n.rotation = {0.0, std::sin(yaw / 2), 0.0, std::cos(yaw / 2)};
    m_.nodes.push_back(n);
    m_.scenes[0].nodes.push_back(static_cast<int>(m_.nodes.size()) - 1);
    triangles_ += mesh_triangles_[static_cast<std::size_t>(mesh)];
  }

  std::size_t triangles() const { return triangles_; }

  Status Write(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".glb" && ext != ".gltf")
      return InvalidArgument(path + ": expected a .glb or .gltf file name");
    const bool binary = ext == ".glb";
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
      return IoError(path + ": cannot write: the folder " + parent.string() + " does not exist");
    // Written next to the destination, then renamed: an interrupted write leaves no half file.
    const std::string tmp = path + ".part" + ext;
    tinygltf::TinyGLTF w;
    if (!w.WriteGltfSceneToFile(&m_, tmp, true, true, !binary, binary)) {
      std::filesystem::remove(tmp);
      return IoError(path + ": cannot write the glTF file");
    }
    std::filesystem::rename(tmp, path, ec);
    if (ec) return IoError(path + ": cannot move the written file into place: " + ec.message());
    return OkStatus();
  }

 private:
  int View(const void* data, std::size_t bytes, int target) {
    tinygltf::Buffer& b = m_.buffers[0];
    while (b.data.size() % 4) b.data.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = b.data.size();
    v.byteLength = bytes;
    if (target >= 0) v.target = target;
    const auto* c = static_cast<const unsigned char*>(data);
    b.data.insert(b.data.end(), c, c + bytes);
    m_.bufferViews.push_back(v);
    return static_cast<int>(m_.bufferViews.size()) - 1;
  }
  int Accessor(int view, int type, int component, std::size_t count, std::vector<double> lo = {},
               std::vector<double> hi = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.type = type;
    a.componentType = component;
    a.count = count;
    a.minValues = std::move(lo);
    a.maxValues = std::move(hi);
    m_.accessors.push_back(a);
    return static_cast<int>(m_.accessors.size()) - 1;
  }

  tinygltf::Model m_;
  std::vector<std::size_t> mesh_triangles_;
  std::size_t triangles_ = 0;
};

constexpr double kBayWidth = 1.0, kHeight = 2.0, kDepth = 0.4, kBoard = 0.02, kBase = 0.12;

// Products and their kinds per board, the same for any detail.
struct Placement {
  int kind, brand;
  Vec3d at;
  double yaw;
  std::string name;
};

std::vector<Placement> Place(const SupermarketOptions& o) {
  std::mt19937_64 g(o.seed);
  const int boards = o.bays * o.shelves;
  const double spacing = (kHeight - kBase) / o.shelves;
  std::vector<int> fitting;
  for (int k = 0; k < static_cast<int>(std::size(kKinds)); ++k)
    if (kKinds[k].h < spacing - kBoard - 0.02) fitting.push_back(k);
  std::vector<Placement> out;
  for (int b = 0; b < o.bays; ++b)
    for (int s = 0; s < o.shelves; ++s) {
      const int board = b * o.shelves + s;
      const int n = o.products / boards + (board < o.products % boards);
      std::vector<int> kinds(static_cast<std::size_t>(n));
      for (int& k : kinds) k = fitting[static_cast<std::size_t>(Below(g, static_cast<int>(fitting.size())))];
      const double room = kBayWidth - kBoard - 0.02;
      auto width = [&] {
        double sum = 0;
        for (int k : kinds) sum += kKinds[k].w;
        return sum + 0.005 * n;
      };
      // Too wide: the widest product gives way to a can until the board holds them.
      while (width() > room) {
        auto widest = std::max_element(kinds.begin(), kinds.end(),
                                       [](int a, int c) { return kKinds[a].w < kKinds[c].w; });
        if (*widest == 2) break;
        *widest = 2;
      }
      const double gap = (room - width() + 0.005 * n) / (n + 1);
      double x = b * kBayWidth + kBoard / 2 + 0.01 + gap;
      const double y = kBase + s * spacing + kBoard;
      for (int i = 0; i < n; ++i) {
        const Kind& k = kKinds[kinds[static_cast<std::size_t>(i)]];
        Placement p;
        p.kind = kinds[static_cast<std::size_t>(i)];
        p.brand = Below(g, kBrands);
        p.yaw = k.cylinder ? 0 : DegToRad(Uniform(g, -4, 4));
        p.at = {x + k.w / 2, y, -0.01 - k.d / 2};
        p.name =
            "product_" + std::to_string(b) + "_" + std::to_string(s) + "_" + std::to_string(i) + "_" + k.name;
        out.push_back(p);
        x += k.w + gap + 0.005;
      }
    }
  return out;
}

std::size_t ProductTriangles(const std::vector<Placement>& placed, int detail) {
  std::size_t per_kind[std::size(kKinds)];
  for (std::size_t k = 0; k < std::size(kKinds); ++k)
    per_kind[k] = KindGeometry(kKinds[k], detail).triangles();
  std::size_t sum = 0;
  for (const Placement& p : placed) sum += per_kind[static_cast<std::size_t>(p.kind)];
  return sum;
}

}  // namespace

const char* ToString(Occluder o) {
  switch (o) {
    case Occluder::kNone:
      return "none";
    case Occluder::kFence:
      return "fence";
    case Occluder::kLattice:
      return "lattice";
    case Occluder::kGlass:
      return "glass";
  }
  return "?";
}

bool ParseOccluder(const std::string& s, Occluder* out) {
  for (Occluder o : {Occluder::kNone, Occluder::kFence, Occluder::kLattice, Occluder::kGlass})
    if (s == ToString(o)) return *out = o, true;
  return false;
}

std::string SupermarketOptions::Check() const {
  if (bays < 1 || bays > 100) return "bays: must be in [1, 100]";
  if (shelves < 1 || shelves > 12) return "shelves: must be in [1, 12] (boards 15 cm apart or more)";
  if (products < 0 || products > bays * shelves * 13)
    return "products: must be in [0, " + std::to_string(bays * shelves * 13) + "] (13 cans fill a board)";
  if (!(occluder_distance_m > 0.02 && occluder_distance_m < 5))
    return "occluder_distance_m: must be in (0.02, 5)";
  if (label_resolution < 4 || label_resolution > 4096) return "label_resolution: must be in [4, 4096]";
  if (triangles > 50'000'000) return "triangles: at most 50,000,000";
  return "";
}

Result<SupermarketInfo> WriteSupermarket(const SupermarketOptions& o, const std::string& path) {
  if (std::string e = o.Check(); !e.empty()) return InvalidArgument("supermarket: " + e);
  const std::vector<Placement> placed = Place(o);
  SupermarketInfo info;
  info.products = static_cast<int>(placed.size());
  info.width_m = o.bays * kBayWidth;
  info.height_m = kHeight;
  // The shelf and floor are about 14 triangles a bay; the products take the rest of the budget.
  int detail = 1;
  if (o.triangles > 0) {
    auto miss = [&](int d) {
      const auto t = static_cast<double>(ProductTriangles(placed, d));
      return std::abs(t - static_cast<double>(o.triangles));
    };
    while (detail < 400 && miss(detail + 1) < miss(detail)) ++detail;
  }
  info.detail = detail;

  Writer w;
  const int grey = w.Material("shelf", {0.75, 0.76, 0.78, 1.0});
  const int floor_mat = w.Material("floor", {0.45, 0.42, 0.40, 1.0});
  // The shelf: a base, uprights, boards and a back panel per bay.
  const auto board = w.Upload(Box(kBayWidth - kBoard, kBoard, kDepth, 1));
  const auto upright = w.Upload(Box(kBoard, kHeight, kDepth + 0.02, 1));
  const auto back = w.Upload(Box(kBayWidth, kHeight, 0.02, 1));
  const auto base = w.Upload(Box(kBayWidth - kBoard, kBase, kDepth, 1));
  const int board_mesh = w.Mesh("shelf board", board, grey),
            upright_mesh = w.Mesh("shelf upright", upright, grey);
  const int back_mesh = w.Mesh("shelf back", back, grey), base_mesh = w.Mesh("shelf base", base, grey);
  const double spacing = (kHeight - kBase) / o.shelves;
  for (int b = 0; b <= o.bays; ++b)
    w.Node("shelf_upright_" + std::to_string(b), upright_mesh, {b * kBayWidth, 0, -kDepth / 2});
  for (int b = 0; b < o.bays; ++b) {
    const double x = (b + 0.5) * kBayWidth;
    w.Node("shelf_back_" + std::to_string(b), back_mesh, {x, 0, -kDepth - 0.01});
    w.Node("shelf_base_" + std::to_string(b), base_mesh, {x, 0, -kDepth / 2});
    for (int s = 0; s < o.shelves; ++s)
      w.Node("shelf_board_" + std::to_string(b) + "_" + std::to_string(s), board_mesh,
             {x, kBase + s * spacing, -kDepth / 2});
  }
  {
    Geometry floor;
    const double W = info.width_m + 2;
    AddGrid(&floor, {-1, 0, 3}, {W, 0, 0}, {0, 0, -4}, 1, 1, {0, 0}, {1, 0}, {0, 1});
    w.Node("floor", w.Mesh("floor", w.Upload(floor), floor_mat), {0, 0, 0});
  }
  // Products: one geometry per kind, one mesh per kind and brand (a glTF mesh names its material).
  std::vector<Writer::Accessors> kind_geometry;
  std::vector<int> meshes;  // kind * kBrands + brand
  for (std::size_t k = 0; k < std::size(kKinds); ++k) {
    kind_geometry.push_back(w.Upload(KindGeometry(kKinds[k], detail)));
    for (int b = 0; b < kBrands; ++b) {
      const std::string name = std::string(kKinds[k].name) + " " + static_cast<char>('A' + b);
      const int tex =
          w.Texture(name + " label", LabelPng(static_cast<int>(k), b, o.label_resolution, o.seed));
      meshes.push_back(w.Mesh(name, kind_geometry.back(), w.Material(name, {1, 1, 1, 1}, tex)));
    }
  }
  for (const Placement& p : placed)
    w.Node(p.name, meshes[static_cast<std::size_t>(p.kind * kBrands + p.brand)], p.at, p.yaw);
  // Occluders in front of the shelf.
  const double z = o.occluder_distance_m, W = info.width_m;
  if (o.occluder == Occluder::kFence || o.occluder == Occluder::kLattice) {
    const int dark = w.Material("metal", {0.15, 0.15, 0.17, 1.0});
    const double bar = 0.02, step = o.occluder == Occluder::kFence ? 0.10 : 0.15;
    const int vertical = w.Mesh("bar vertical", w.Upload(Box(bar, kHeight, bar, 1)), dark);
    const std::string kind = o.occluder == Occluder::kFence ? "fence" : "lattice";
    int i = 0;
    for (double x = step / 2; x < W; x += step)
      w.Node(kind + "_v" + std::to_string(i++), vertical, {x, 0, z});
    const int horizontal = w.Mesh("bar horizontal", w.Upload(Box(W, bar, bar, 1)), dark);
    i = 0;
    if (o.occluder == Occluder::kFence) {
      for (double y : {0.05, kHeight - bar})
        w.Node(kind + "_h" + std::to_string(i++), horizontal, {W / 2, y, z});
    } else {
      for (double y = step / 2; y < kHeight; y += step)
        w.Node(kind + "_h" + std::to_string(i++), horizontal, {W / 2, y, z});
    }
  } else if (o.occluder == Occluder::kGlass) {
    const int glass = w.Material("glass", {0.85, 0.92, 1.0, 0.2}, -1, /*blend=*/true);
    w.Node("glass_pane", w.Mesh("glass pane", w.Upload(Box(W, kHeight, 0.006, 1)), glass), {W / 2, 0, z});
  }
  info.triangles = w.triangles();
  if (Status s = w.Write(path); !s.ok()) return s;
  return info;
}

std::string VideoSphereOptions::Check() const {
  if (!(radius_m > 0.1 && radius_m < 1000)) return "radius_m: must be in (0.1, 1000)";
  if (slices < 8 || slices > 2048 || stacks < 4 || stacks > 1024)
    return "slices, stacks: must be in [8, 2048] and [4, 1024]";
  if (!IsFinite(centre)) return "centre: must be finite";
  return "";
}

Result<std::size_t> WriteVideoSphere(const VideoSphereOptions& o, const std::string& path) {
  if (std::string e = o.Check(); !e.empty()) return InvalidArgument("video sphere: " + e);
  const scene::Mesh m = UvSphere(o.radius_m, o.slices, o.stacks, /*inward=*/true);
  Geometry g;
  g.p = m.positions;
  g.uv = m.uv[0];
  g.idx = m.indices;
  for (const Vec3f& p : m.positions) g.n.push_back(-glm::normalize(p));  // toward the viewer inside
  Writer w;
  const int tex = w.Texture("latitude-longitude grid", GridPng(512, 256));
  w.Node("video", w.Mesh("video sphere", w.Upload(g), w.Material("video", {1, 1, 1, 1}, tex)), o.centre);
  if (Status s = w.Write(path); !s.ok()) return s;
  return g.triangles();
}

std::vector<ViewingEvent> SimulateLooks(const Scene& scene, const RayCaster& caster,
                                        const std::vector<int>& nodes, const LookOptions& o) {
  std::vector<ViewingEvent> out;
  if (nodes.empty()) return out;
  const SceneState state = RestState(scene);
  // Each node's local bounding box.
  std::vector<std::pair<Vec3d, Vec3d>> box(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Mesh& m =
        scene.meshes[static_cast<std::size_t>(scene.nodes[static_cast<std::size_t>(nodes[i])].mesh)];
    Vec3d lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    for (const Vec3f& p : m.positions) lo = glm::min(lo, Vec3d(p)), hi = glm::max(hi, Vec3d(p));
    box[i] = {lo, hi};
  }
  std::mt19937_64 g(o.seed);
  Timestamp t = o.start;
  for (std::size_t n = 0; n < o.count; ++n) {
    const auto i = static_cast<std::size_t>(Below(g, static_cast<int>(nodes.size())));
    const auto& [lo, hi] = box[i];
    const Vec3d c = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    const Vec3d local = c + o.spread * half * Vec3d(Uniform(g, -1, 1), Uniform(g, -1, 1), Uniform(g, -1, 1));
    const Mat4d& w = state.world_from_node[static_cast<std::size_t>(nodes[i])];
    const Vec3d q = Vec3d(w * glm::dvec4(local, 1.0));
    const Vec3d head(q.x + Uniform(g, -o.lateral_m, o.lateral_m),
                     Uniform(g, o.eye_height_m[0], o.eye_height_m[1]),
                     Uniform(g, o.distance_m[0], o.distance_m[1]));
    const double seconds = Uniform(g, o.duration_s[0], o.duration_s[1]);
    const Vec3d f = glm::normalize(q - head);
    const Vec3d right = glm::normalize(glm::cross(f, Vec3d(0, 1, 0))), up = glm::cross(right, f);
    ViewingEvent e;
    e.type = EventKind::kFixation;
    e.start = t;
    e.duration = FromSeconds(seconds);
    t += e.duration + FromSeconds(0.04);
    e.frame = GazeFrame::kHead;
    e.direction = {0, 0, -1};
    Rigid3d pose;
    pose.rotation = glm::quat_cast(glm::dmat3(right, up, -f));
    pose.translation = head;
    e.world_from_head = pose;
    const Rigid3d head_from_world = pose.Inverse();
    for (int k = 0; k < 2; ++k) {
      e.eye_origin[static_cast<std::size_t>(k)] = Vec3d((k == 0 ? -0.5 : 0.5) * o.ipd_m, 0, 0);
      e.eye_direction[static_cast<std::size_t>(k)] =
          glm::normalize(head_from_world * q - e.eye_origin[static_cast<std::size_t>(k)]);
    }
    const Hit h = caster.Cast(Ray{head, f});
    if (!h.hit()) continue;
    e.point_of_regard = h.point;
    e.object = scene.nodes[static_cast<std::size_t>(h.node)].name;
    e.uv = Vec2d(h.uv);
    e.local_point = h.local_point;
    e.depth_m = h.distance;
    e.por_status = PorStatus::kRaycast;
    out.push_back(std::move(e));
  }
  return out;
}

Result<Shelf> LoadShelf(const std::string& path, const LookOptions& looks) {
  Shelf out;
  REGARD_ASSIGN_OR_RETURN(out.scene, LoadScene(path));
  TargetOptions to;
  to.patterns = {"product_*"};
  REGARD_ASSIGN_OR_RETURN(out.targets, SelectTargets(out.scene, to));
  const auto t0 = std::chrono::steady_clock::now();
  REGARD_ASSIGN_OR_RETURN(RayCaster rc, RayCaster::Create(out.scene));
  out.caster_build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.caster.emplace(std::move(rc));
  std::vector<int> nodes;
  for (const Target& t : out.targets.targets) nodes.push_back(t.nodes[0]);
  out.looks = SimulateLooks(out.scene, *out.caster, nodes, looks);
  return out;
}

Result<Shelf> MakeShelf(const SupermarketOptions& options, const LookOptions& looks,
                        const std::string& path) {
  REGARD_ASSIGN_OR_RETURN(SupermarketInfo info, WriteSupermarket(options, path));
  REGARD_ASSIGN_OR_RETURN(Shelf out, LoadShelf(path, looks));
  out.info = info;
  return out;
}

}  // namespace regard::scene
