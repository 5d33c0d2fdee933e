#include "regard/heatmap/bake.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include "block_kernel.h"
#include "depth_map.h"
#include "event_kernel.h"
#include "runs.h"
#if REGARD_WITH_GL
#include "gl/baker.h"
#endif
#include "regard/core/files.h"
#include "regard/scene/uv_raster.h"

namespace regard::heatmap {

std::string AttentionModel::Check() const {
  if (!(theta_deg > 0 && theta_deg < 45)) return "theta_deg: must be in (0, 45)";
  if (!(cutoff_sigmas > 0)) return "cutoff_sigmas: must be > 0";
  return "";
}

double AttentionModel::DroppedMass() const { return std::exp(-cutoff_sigmas * cutoff_sigmas / 2); }

std::string BakeOptions::Check() const {
  if (std::string e = model.Check(); !e.empty()) return "model." + e;
  if (!(resolution >= 0 && resolution <= 16384)) return "resolution: must be in [0 (automatic), 16384]";
  if (!(near_m > 0)) return "near_m: must be > 0";
  if (!(max_resolution >= 16 && max_resolution <= 16384)) return "max_resolution: must be in [16, 16384]";
  if (uv_set != 0 && uv_set != 1) return "uv_set: must be 0 or 1";
  if (shadow_map_stride < 1 || shadow_map_stride > 64) return "shadow_map_stride: must be in [1, 64]";
  if (!(shadow_map_resolution >= 4 && shadow_map_resolution <= 4096))
    return "shadow_map_resolution: must be in [4, 4096]";
  if (jobs < 0 || jobs > 256) return "jobs: must be in [0 (one per core), 256]";
  return "";
}

AttentionSet& AttentionSet::operator+=(const AttentionSet& o) {
  if (textures.empty()) return *this = o;
  REGARD_CHECK(o.textures.size() == textures.size() || o.textures.empty());
  for (std::size_t i = 0; i < o.textures.size(); ++i) textures[i] += o.textures[i];
  return *this;
}

AttentionSet& AttentionSet::operator+=(AttentionSet&& o) {
  if (&o == this) return *this += static_cast<const AttentionSet&>(o);
  if (textures.empty()) return *this = std::move(o);
  REGARD_CHECK(o.textures.size() == textures.size() || o.textures.empty());
  for (std::size_t i = 0; i < o.textures.size(); ++i) textures[i] += std::move(o.textures[i]);
  return *this;
}

namespace {
// The mesh's surface area (its own frame) and the share of UV space its triangles cover, clamped
// to [1e-6, 1].
std::pair<double, double> Areas(const scene::Mesh& m, int uv_set) {
  const std::vector<Vec2f>& uv = m.uv[uv_set];
  double area = 0, uv_area = 0;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const std::uint32_t* i = &m.indices[3 * t];
    area += 0.5 * glm::length(glm::cross(Vec3d(m.positions[i[1]]) - Vec3d(m.positions[i[0]]),
                                         Vec3d(m.positions[i[2]]) - Vec3d(m.positions[i[0]])));
    if (!uv.empty())
      uv_area +=
          0.5 * std::abs(scene::Cross2(Vec2d(uv[i[1]]) - Vec2d(uv[i[0]]), Vec2d(uv[i[2]]) - Vec2d(uv[i[0]])));
  }
  return {area, std::clamp(uv_area, 1e-6, 1.0)};
}
}  // namespace

double TexelArea(const scene::Mesh& mesh, int resolution, int uv_set) {
  const auto [area, uv_area] = Areas(mesh, uv_set);
  return area / uv_area / (static_cast<double>(resolution) * resolution);
}

std::uint64_t EstimateBakeBytes(const scene::Scene& scene, const scene::TargetSet& targets,
                                const BakeOptions& options) {
  double bytes = 0;
  std::vector<char> surface(scene.meshes.size(), 0);
  for (const scene::Target& t : targets.targets) {
    const scene::Mesh& mesh = scene.meshes[static_cast<std::size_t>(t.mesh)];
    const int res = options.resolution > 0 ? options.resolution : AutoResolution(mesh, options);
    const double texels = static_cast<double>(res) * res;
    const double share = std::clamp(Areas(mesh, options.uv_set).second, 0.0, 1.0);
    if (!surface[static_cast<std::size_t>(t.mesh)]) {
      surface[static_cast<std::size_t>(t.mesh)] = 1;
      bytes += 28.0 * share * texels;
    }
    bytes += 8.0 * share * texels + 5.0 * texels;
  }
  return static_cast<std::uint64_t>(std::min(bytes, 1.8e19));
}

std::uint64_t AvailableMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  std::uint64_t limit = pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
                                              : std::numeric_limits<std::uint64_t>::max();
  struct rlimit as {};
  if (::getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY)
    limit = std::min<std::uint64_t>(limit, as.rlim_cur);
  return limit;
}

std::uint64_t AllowedBakeBytes(const BakeOptions& options) {
  return options.max_memory_bytes > 0 ? options.max_memory_bytes : AvailableMemoryBytes();
}

int AutoResolution(const scene::Mesh& m, const BakeOptions& o) {
  const auto [area, uv_area] = Areas(m, o.uv_set);
  const double texel = 0.5 * o.near_m * std::tan(DegToRad(o.model.theta_deg));
  const double need = std::sqrt(area / uv_area) / texel;
  int res = 16;
  while (res < o.max_resolution && res < need) res *= 2;
  return std::min(res, o.max_resolution);
}

const char* ToString(Visibility v) {
  switch (v) {
    case Visibility::kExact:
      return "exact";
    case Visibility::kShadowMap:
      return "shadowmap";
    case Visibility::kNone:
      return "none";
  }
  return "?";
}

const char* ToString(Backend b) {
  switch (b) {
    case Backend::kCpu:
      return "cpu";
    case Backend::kGl:
      return "gl";
    case Backend::kAuto:
      return "auto";
  }
  return "?";
}

std::string SettingsText(const BakeOptions& o, Backend backend) {
  std::string s = "backend=";
  s += ToString(backend);
  s += " kernel=";
  s += o.model.kernel == Kernel::kCone ? "cone" : "gaussian";
  s += " theta_deg=" + ExactText(o.model.theta_deg) + " cutoff_sigmas=" + ExactText(o.model.cutoff_sigmas);
  s += " along_depth=" + std::to_string(o.model.along_depth);
  s += " visibility=";
  s += ToString(o.visibility);
  s += " shadow_map_resolution=" + std::to_string(o.shadow_map_resolution);
  s += " shadow_map_stride=" + std::to_string(o.shadow_map_stride);
  s += " resolution=" + std::to_string(o.resolution) + " near_m=" + ExactText(o.near_m);
  s += " max_resolution=" + std::to_string(o.max_resolution) + " uv_set=" + std::to_string(o.uv_set);
  s += " whole_uv_space=" + std::to_string(o.whole_uv_space);
  return s;
}

bool ParseBackend(const std::string& s, Backend* out) {
  for (Backend b : {Backend::kCpu, Backend::kGl, Backend::kAuto})
    if (s == ToString(b)) return *out = b, true;
  return false;
}

Result<std::unique_ptr<Baker>> MakeBaker(Backend backend, const scene::Scene& scene,
                                         const scene::TargetSet& targets, scene::RayCaster* caster,
                                         const scene::Motion* motion, const BakeOptions& options,
                                         std::string* note) {
  const std::uint64_t need = EstimateBakeBytes(scene, targets, options), have = AllowedBakeBytes(options);
  if (need > have) {
    auto gb = [](std::uint64_t b) {
      char text[32];
      std::snprintf(text, sizeof text, "%.1f GB", static_cast<double>(b) / 1e9);
      return std::string(text);
    };
    return InvalidArgument("bake: " + std::to_string(targets.targets.size()) + " target(s) at " +
                           (options.resolution > 0 ? std::to_string(options.resolution) + "²"
                                                   : "the automatic resolution (at most " +
                                                         std::to_string(options.max_resolution) + "²)") +
                           " need about " + gb(need) + ", more than the " + gb(have) +
                           (options.max_memory_bytes > 0 ? " allowed" : " this machine has") +
                           "; lower the resolution (or max_resolution), bake fewer targets at once, or allow "
                           "more memory");
  }
  auto cpu = [&]() -> Result<std::unique_ptr<Baker>> {
    REGARD_ASSIGN_OR_RETURN(CpuBaker b, CpuBaker::Create(scene, targets, caster, motion, options));
    return std::unique_ptr<Baker>(std::make_unique<CpuBaker>(std::move(b)));
  };
  if (backend == Backend::kCpu) return cpu();
#if REGARD_WITH_GL
  auto gl = gl::MakeGlBaker(scene, targets, motion, options);
  if (gl.ok() || backend == Backend::kGl) {
    if (gl.ok() && note) *note = "baking on " + (*gl)->backend();
    return gl;
  }
  if (note) *note = "baking on the cpu: " + gl.status().message();
#else
  if (backend == Backend::kGl)
    return Unsupported("this build has no gl baker (built with -DREGARD_WITH_GL=OFF)");
  if (note) *note = "baking on the cpu: this build has no gl baker";
#endif
  return cpu();
}

bool ParseVisibility(const std::string& s, Visibility* out) {
  for (Visibility v : {Visibility::kExact, Visibility::kShadowMap, Visibility::kNone})
    if (s == ToString(v)) return *out = v, true;
  return false;
}

BakeStats& BakeStats::operator+=(const BakeStats& o) {
  events += o.events, baked += o.baked, texel_updates += o.texel_updates;
  visibility_rays += o.visibility_rays, shadow_maps += o.shadow_maps, exact_fallbacks += o.exact_fallbacks;
  blocks_whole += o.blocks_whole, blocks_per_texel += o.blocks_per_texel, shadow_rays += o.shadow_rays;
  return *this;
}

std::size_t TexelSurface::bytes() const {
  return slots() * (6 * sizeof(float) + sizeof(std::uint32_t)) + blocks.size() * sizeof(Block) +
         tiles.size() * sizeof(Tile);
}

TexelSurface BuildTexelSurface(const scene::Mesh& m, int res, int uv_set) {
  TexelSurface s;
  s.resolution = res;
  const std::vector<Vec2f>& uv = m.uv[uv_set];
  if (uv.empty()) return s;
  std::vector<char> taken(static_cast<std::size_t>(res) * res, 0);
  std::vector<std::uint32_t> texel;
  std::vector<Vec3f> point, normal;
  for (std::size_t t = 0; t < m.triangle_count(); ++t) {
    const std::uint32_t* i = &m.indices[3 * t];
    if (!IsFinite(uv[i[0]]) || !IsFinite(uv[i[1]]) || !IsFinite(uv[i[2]])) continue;
    const Vec3d p0(m.positions[i[0]]), p1(m.positions[i[1]]), p2(m.positions[i[2]]);
    const Vec3d n = glm::cross(p1 - p0, p2 - p0);
    if (!(glm::length(n) > 0)) {
      ++s.degenerate;
      continue;
    }
    const Vec3f nf(glm::normalize(n));
    const double r = res;
    scene::RasterizeTriangle(
        Vec2d(uv[i[0]]) * r, Vec2d(uv[i[1]]) * r, Vec2d(uv[i[2]]) * r, res,
        [&](int x, int y, const Vec3d& w) {
          const std::size_t k = static_cast<std::size_t>(y) * res + x;
          if (taken[k]) {
            ++s.overlapped;
            return;
          }
          taken[k] = 1;
          texel.push_back(static_cast<std::uint32_t>(y) << 16 | static_cast<std::uint32_t>(x));
          point.emplace_back(w.x * p0 + w.y * p1 + w.z * p2);
          normal.push_back(nf);
        });
  }
  if (point.empty()) return s;
  // Tile by tile (row-major), 8 × 8 blocks within a tile (row-major), texels row-major within a
  // block: a block's points are one run that writes to one block of the texture.
  constexpr auto kTile = static_cast<std::uint32_t>(TexelSurface::kTile),
                 kBlock = static_cast<std::uint32_t>(TexelSurface::kBlock);
  s.tiles_per_side = (res + TexelSurface::kTile - 1) / TexelSurface::kTile;
  const std::size_t n = point.size();
  // The tile, the block in it, then the place in the block (10 bits for a tile's 1,024 texels).
  auto key = [&](std::size_t p) {
    const std::uint32_t x = texel[p] & 0xFFFF, y = texel[p] >> 16;
    const std::uint64_t tile = static_cast<std::uint64_t>(y / kTile) * s.tiles_per_side + x / kTile;
    const std::uint32_t block = (y % kTile / kBlock) * (kTile / kBlock) + x % kTile / kBlock;
    return tile << 10 | block << 6 | AttentionTexture::PlaceInBlock(x, y);
  };
  std::vector<std::uint64_t> keys(n);
  for (std::size_t p = 0; p < n; ++p) keys[p] = key(p);
  std::vector<std::uint32_t> order(n);
  for (std::size_t p = 0; p < n; ++p) order[p] = static_cast<std::uint32_t>(p);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  // The cone about the normals of points order[from, to): `axis` (their sum) made their mean
  // direction, and the largest angle of a normal from it, a little wider (π where they cancel out).
  auto cone = [&](std::size_t from, std::size_t to, Vec3d* axis) {
    if (!(glm::length(*axis) > 1e-6)) return kPi;
    *axis = glm::normalize(*axis);
    double spread = 0;
    for (std::size_t k = from; k < to; ++k)
      spread = std::max(spread, AngleBetween(*axis, Vec3d(normal[order[k]])));
    return std::min(spread + 1e-5, kPi);
  };
  // Each block's 64 slots in a row, NaN where no chart covers the texel.
  std::size_t blocks = 0;
  for (std::size_t o = 0; o < n; ++o) blocks += o == 0 || keys[order[o]] >> 6 != keys[order[o - 1]] >> 6;
  const std::size_t slots = blocks * internal::kBlockTexels;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  s.px.assign(slots, nan), s.py.assign(slots, nan), s.pz.assign(slots, nan);
  s.nx.assign(slots, nan), s.ny.assign(slots, nan), s.nz.assign(slots, nan), s.texel.resize(slots);
  s.texels = n;
  s.blocks.reserve(blocks);
  for (std::size_t first = 0; first < n;) {
    const std::uint64_t tile = keys[order[first]] >> 10;
    TexelSurface::Tile t;
    t.first_block = static_cast<std::uint32_t>(s.blocks.size());
    std::size_t end = first;
    Vec3d tile_sum(0.0), tile_axis(0.0);
    while (end < n && keys[order[end]] >> 10 == tile) {
      const std::uint64_t block = keys[order[end]] >> 6;
      const auto base = static_cast<std::uint32_t>(s.blocks.size() * internal::kBlockTexels);
      const std::uint32_t t0 = texel[order[end]];
      const std::uint32_t bx = (t0 & 0xFFFF) / kBlock * kBlock, by = (t0 >> 16) / kBlock * kBlock;
      for (std::uint32_t q = 0; q < internal::kBlockTexels; ++q)
        s.texel[base + q] = (by + q / kBlock) << 16 | (bx + q % kBlock);
      std::uint64_t covered = 0;
      Vec3d c(0.0), axis(0.0);
      std::size_t last = end;
      for (; last < n && keys[order[last]] >> 6 == block; ++last) {
        const std::size_t p = order[last], q = keys[p] & 63, o = base + q;
        s.px[o] = point[p].x, s.py[o] = point[p].y, s.pz[o] = point[p].z;
        s.nx[o] = normal[p].x, s.ny[o] = normal[p].y, s.nz[o] = normal[p].z;
        covered |= std::uint64_t{1} << q;
        c += Vec3d(point[p]), axis += Vec3d(normal[p]);
      }
      tile_sum += c, tile_axis += axis;
      // A bounding sphere about the mean point, and the cone of normals about their mean.
      c /= static_cast<double>(last - end);
      double r = 0;
      for (std::size_t k = end; k < last; ++k) r = std::max(r, glm::distance(c, Vec3d(point[order[k]])));
      const double spread = cone(end, last, &axis);
      s.blocks.push_back({Vec3f(c), static_cast<float>(r) * 1.0001f + 1e-7f, base,
                          static_cast<std::uint32_t>(AttentionTexture::BlockAddress(bx, by, res)), covered,
                          Vec3f(axis), static_cast<float>(std::cos(spread)),
                          static_cast<float>(std::sin(spread))});
      end = last;
    }
    t.block_end = static_cast<std::uint32_t>(s.blocks.size());
    // A sphere about the tile's mean point around its blocks' spheres.
    const Vec3d c = tile_sum / static_cast<double>(end - first);
    double r = 0;
    for (std::uint32_t b = t.first_block; b < t.block_end; ++b)
      r = std::max(r, glm::distance(c, Vec3d(s.blocks[b].centre)) + s.blocks[b].radius);
    t.centre = Vec3f(c);
    t.radius = static_cast<float>(r) * 1.0001f + 1e-7f;
    const double spread = cone(first, end, &tile_axis);
    t.axis = Vec3f(tile_axis);
    t.cos_spread = static_cast<float>(std::cos(spread)), t.sin_spread = static_cast<float>(std::sin(spread));
    s.tiles.push_back(t);
    first = end;
  }
  return s;
}

namespace {

// Sorts events along a Morton (Z-order) curve through their points of regard, on a grid of 1 cm
// cells over their bounding box; stable, so that events in one cell keep their order.
void SpatialOrder(std::vector<const ViewingEvent*>* events) {
  if (events->size() < 2) return;
  Vec3d lo(std::numeric_limits<double>::infinity());
  for (const ViewingEvent* e : *events) lo = glm::min(lo, *e->point_of_regard);
  constexpr double kCell = 0.01;
  constexpr std::uint32_t kMax = (1u << 21) - 1;
  auto spread = [](std::uint64_t v) {  // the 21 bits of v, two zero bits after each
    v &= 0x1FFFFF;
    v = (v | v << 32) & 0x1F00000000FFFFull;
    v = (v | v << 16) & 0x1F0000FF0000FFull;
    v = (v | v << 8) & 0x100F00F00F00F00Full;
    v = (v | v << 4) & 0x10C30C30C30C30C3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
  };
  std::vector<std::pair<std::uint64_t, const ViewingEvent*>> keyed;
  keyed.reserve(events->size());
  for (const ViewingEvent* e : *events) {
    const Vec3d q = (*e->point_of_regard - lo) / kCell;
    auto cell = [&](double c) {
      return static_cast<std::uint64_t>(std::min(static_cast<double>(kMax), std::max(0.0, c)));
    };
    keyed.emplace_back(spread(cell(q.x)) | spread(cell(q.y)) << 1 | spread(cell(q.z)) << 2, e);
  }
  std::stable_sort(keyed.begin(), keyed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (std::size_t i = 0; i < keyed.size(); ++i) (*events)[i] = keyed[i].second;
}

enum class Facing : std::uint8_t { kAwayAll, kTowardAll, kMixed };

// Whether every texel of a block (or of a tile) faces the eye at `e` (the node's frame), or none
// does: with c, r its sphere, for a normal n within `spread` of the axis and a point x in the sphere,
// n·(e − x) ≥ n·(e − c) − r ≥ |e − c| cos(α + spread) − r, α the angle between axis and e − c;
// and at most |e − c| cos(α − spread) + r. `flip` turns the winding round for mirroring nodes.
// (With spread < π/2 and α ≤ π, cos(α + spread) > 0 means α + spread < π/2, and cos(α − spread) < 0
// means α − spread > π/2.)
// In terms of A = |e − c| cos α and B = |e − c| sin α ≥ 0, without divisions: toward all where
// A cos(spread) − r > B sin(spread), away from all where B sin(spread) < −(A cos(spread) + r); both
// sides squared where the left one is positive, so that B² = |e − c|² − A² needs no square root.
template <class Patch>
Facing FacingOf(const Patch& b, const Vec3f& e, float flip) {
  if (!(b.cos_spread > 0)) return Facing::kMixed;
  const Vec3f to_eye = e - b.centre;
  const float dist2 = glm::dot(to_eye, to_eye);
  if (!(dist2 > b.radius * b.radius)) return Facing::kMixed;
  const float A = flip * glm::dot(b.axis, to_eye);
  const float Bs2 = std::max(0.0f, dist2 - A * A) * (b.sin_spread * b.sin_spread);
  const float toward = A * b.cos_spread - b.radius, away = -(A * b.cos_spread + b.radius);
  if (toward > 0 && toward * toward > Bs2) return Facing::kTowardAll;
  if (away > 0 && away * away > Bs2) return Facing::kAwayAll;
  return Facing::kMixed;
}

// Whether nothing in the depth map lies in front of the block: every pixel ray through the image of
// the block's sphere reaches at least the nearer of the centre's depth and the block's own depth
// along that ray, less the sphere's diameter (the slack lets the block's own surface be met a little
// early). The block's own depth along a ray: where the ray meets the plane through the block's
// centre across its mean normal, for a block whose normals stay within 18° of it (a slanted block
// comes nearer than its centre on one side), from eight radii nearer than its centre (the rim of
// the image of a block slanted by 83°) to the sphere's far side. (Clamped to the sphere's own
// depth range instead, 2 % of the blocks on the benchmark's shelf failed the test only to have
// every texel seen by the per-texel test.)
// Then each texel of the block that faces the eye counts as seen (a front-facing patch this small
// cannot hide itself). e: the map frame from the node's frame (q = B x + C) and the map's scale,
// N the normals' map (B's inverse transpose, row-major). Blocks whose image spans more than 16 × 16
// pixels, or holds no pixel centre, are left to the per-texel test.
bool Unoccluded(internal::DepthMap& m, const internal::ShadowEye& e, const float* N,
                const TexelSurface::Block& b, internal::Isa isa) {
  const float *B = e.b, *C = e.c;
  const Vec3f& x = b.centre;
  const float qx = B[0] * x.x + B[1] * x.y + B[2] * x.z + C[0];
  const float qy = B[3] * x.x + B[4] * x.y + B[5] * x.z + C[1];
  const float qz = B[6] * x.x + B[7] * x.y + B[8] * x.z + C[2];
  const float r = b.radius;
  if (!(qz > 2 * r)) return false;
  // One division a block: the map's own factors are the eye's (to_px and its inverse, per_px).
  const float to_px = e.to_px, per_px = e.footprint, half = e.half_n;
  const float over_z = to_px / qz, u = qx * over_z + half, v = qy * over_z + half;
  // The sphere's image radius in pixels, r · to_px / (qz − r), from above: 1 / (1 − t) ≤ 1 + 2t
  // for t = r / qz ≤ 1/2.
  const float disc = r * over_z * (1 + 2 * r * over_z * per_px);
  // The range of pixels whose centres can lie within `disc` of (u, v), rounded by conversion
  // toward zero after clamping to [−1, n] (so that a block far off the map cannot overflow an int).
  auto ceil_in = [&](float t) {
    t = std::clamp(t, -1.0f, static_cast<float>(m.n));
    const auto k = static_cast<int>(t);
    return k + (static_cast<float>(k) < t);
  };
  auto floor_in = [&](float t) {
    t = std::clamp(t, -1.0f, static_cast<float>(m.n));
    const auto k = static_cast<int>(t);
    return k - (static_cast<float>(k) > t);
  };
  const int i0 = std::max(0, ceil_in(u - disc - 0.5f)), i1 = std::min(m.n - 1, floor_in(u + disc - 0.5f));
  const int j0 = std::max(0, ceil_in(v - disc - 0.5f)), j1 = std::min(m.n - 1, floor_in(v + disc - 0.5f));
  if (i1 < i0 || j1 < j0 || i1 - i0 > 16 || j1 - j0 > 16) return false;
  const float dist = std::sqrt(qx * qx + qy * qy + qz * qz);
  const float centre_ok = dist - 2 * r;
  // The pixels within the disc that are nearer than the centre allows or not worked out yet, in
  // row-major order: each is worked out (in that order, so that a failing block casts no more
  // than before) and, if nearer, held against the block's own depth along its ray.
  std::int32_t near_px[17 * 17];
  int listed = 0;
  if (!internal::DiscPixels(m.depths(), m.n, i0, i1, j0, j1, u, v, disc * disc, centre_ok, near_px, &listed,
                            isa))
    return false;
  // The plane across the block's mean normal, worked out for the first pixel that needs it.
  const bool flat = b.cos_spread >= 0.95f;
  float nx = 0, ny = 0, nz = 0, plane = 0;
  bool have_plane = false;
  for (int k = 0; k < listed; ++k) {
    const std::int32_t px = near_px[k];
    const float depth = m.AtPixel(px);
    if (depth >= centre_ok) continue;  // no nearer than the centre allows
    if (!flat) return false;
    if (!have_plane) {
      const Vec3f& a = b.axis;
      nx = N[0] * a.x + N[1] * a.y + N[2] * a.z, ny = N[3] * a.x + N[4] * a.y + N[5] * a.z,
      nz = N[6] * a.x + N[7] * a.y + N[8] * a.z;
      plane = nx * qx + ny * qy + nz * qz;  // n · q_c: the plane is n · q = plane
      have_plane = true;
    }
    // The pixel's ray q = t · (s, w, 1) / |(s, w, 1)|.
    const float s = (static_cast<float>(px % m.n) + 0.5f - half) * per_px,
                w = (static_cast<float>(px / m.n) + 0.5f - half) * per_px;
    const float along = nx * s + ny * w + nz;
    const float len = std::sqrt(s * s + w * w + 1);
    float own = std::abs(along) * (dist + r) * len > std::abs(plane) ? plane / along * len : dist + r;
    own = std::clamp(own, dist - 8 * r, dist + r);
    if (depth < own - 2 * r) return false;
  }
  return true;
}

}  // namespace

Result<CpuBaker> CpuBaker::Create(const scene::Scene& scene, const scene::TargetSet& targets,
                                  scene::RayCaster* caster, const scene::Motion* motion,
                                  const BakeOptions& options) {
  if (std::string e = options.Check(); !e.empty()) return InvalidArgument("bake options: " + e);
  if (!caster && options.visibility != Visibility::kNone)
    return InvalidArgument(std::string("bake: ") + ToString(options.visibility) +
                           " visibility needs a ray caster");
  CpuBaker b;
  b.scene_ = &scene;
  b.targets_ = &targets;
  b.caster_ = caster;
  b.motion_ = motion;
  b.options_ = options;
  b.surfaces_.resize(scene.meshes.size());
  b.bounds_.resize(scene.meshes.size());
  std::vector<std::size_t> built;  // meshes with a surface of their own
  for (const scene::Target& t : targets.targets) {
    const auto m = static_cast<std::size_t>(t.mesh);
    if (b.surfaces_[m]) continue;
    const scene::Mesh& mesh = scene.meshes[m];
    const int res = options.resolution > 0 ? options.resolution : AutoResolution(mesh, options);
    // Meshes with the same triangles and UVs (one product in several colours) share a surface.
    for (std::size_t o : built) {
      const scene::Mesh& other = scene.meshes[o];
      if (b.surfaces_[o]->resolution == res && other.indices == mesh.indices &&
          other.positions == mesh.positions && other.uv[options.uv_set] == mesh.uv[options.uv_set]) {
        b.surfaces_[m] = b.surfaces_[o];
        b.bounds_[m] = b.bounds_[o];
        break;
      }
    }
    if (b.surfaces_[m]) continue;
    auto s = std::make_shared<const TexelSurface>(BuildTexelSurface(mesh, res, options.uv_set));
    Vec3d c(0.0);
    for (std::size_t i = 0; i < s->slots(); ++i)
      if (s->Covered(i)) c += Vec3d(s->px[i], s->py[i], s->pz[i]);
    if (s->texels) c /= static_cast<double>(s->texels);
    double r = 0;
    for (std::size_t i = 0; i < s->slots(); ++i)
      if (s->Covered(i)) r = std::max(r, glm::distance(Vec3d(s->px[i], s->py[i], s->pz[i]), c));
    b.bounds_[m] = {c, r};
    b.surfaces_[m] = std::move(s);
    built.push_back(m);
  }
  return b;
}

std::vector<std::uint8_t> CoverageOf(const TexelSurface& s) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(s.resolution) * s.resolution, 0);
  for (std::size_t i = 0; i < s.slots(); ++i)
    if (s.Covered(i))
      out[static_cast<std::size_t>(s.texel[i] >> 16) * s.resolution + (s.texel[i] & 0xFFFF)] = 1;
  return out;
}

std::vector<std::uint8_t> CpuBaker::Coverage(std::size_t i) const {
  return CoverageOf(*surfaces_[static_cast<std::size_t>(targets_->targets[i].mesh)]);
}

std::vector<std::string> CpuBaker::warnings() const {
  std::vector<std::string> out;
  for (const scene::Target& t : targets_->targets) {
    const TexelSurface& s = *surfaces_[static_cast<std::size_t>(t.mesh)];
    const std::size_t claimed = s.texels + s.overlapped;
    if (claimed > 0 && static_cast<double>(s.overlapped) > 0.01 * static_cast<double>(claimed)) {
      char share[16];
      std::snprintf(share, sizeof share, "%.1f",
                    100.0 * static_cast<double>(s.overlapped) / static_cast<double>(claimed));
      out.push_back(
          t.name + ": " + share +
          " % of the texels its triangles cover are covered twice (overlapping UVs): "
          "the surface behind the later triangles gets no attention of its own; give it its own UV space "
          "(regard scene --uv-images shows where)");
    }
    if (s.degenerate > 0)
      out.push_back(t.name + ": " + std::to_string(s.degenerate) +
                    " triangle(s) of zero area are left out (no surface to paint)");
  }
  return out;
}

std::size_t CpuBaker::surface_bytes(std::size_t i) const {
  return surfaces_[static_cast<std::size_t>(targets_->targets[i].mesh)]->bytes();
}

std::size_t CpuBaker::surface_bytes() const {
  std::vector<const TexelSurface*> seen;
  std::size_t bytes = 0;
  for (const auto& s : surfaces_)
    if (s && std::find(seen.begin(), seen.end(), s.get()) == seen.end())
      seen.push_back(s.get()), bytes += s->bytes();
  return bytes;
}

BakeStats CpuBaker::Bake(const std::vector<ViewingEvent>& events, AttentionSet* out) {
  const std::vector<scene::Target>& targets = targets_->targets;
  auto init = [&](AttentionSet* set) {
    if (!set->textures.empty()) return;
    for (const scene::Target& t : targets) {
      set->names.push_back(t.name);
      set->textures.emplace_back(surfaces_[static_cast<std::size_t>(t.mesh)]->resolution);
    }
  };
  init(out);
  std::vector<const ViewingEvent*> todo;
  for (const ViewingEvent& e : events)
    if (internal::Bakeable(e)) todo.push_back(&e);
  Report(events.size() - todo.size());
  // In a static scene, events on one object follow each other (the sum does not depend on the
  // order beyond round-off), so that its tiles and texel points stay in cache from one event to the
  // next, and each thread's run covers its own part of the scene. A moving scene keeps time order.
  if (!motion_) SpatialOrder(&todo);
  int jobs =
      options_.jobs > 0 ? options_.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(jobs), todo.size() / 8 + 1));
  // Moving scenes change the ray caster for every event: each further job needs its own.
  std::vector<std::optional<scene::RayCaster>> casters(static_cast<std::size_t>(jobs));
  if (jobs > 1 && motion_ && caster_)
    for (std::size_t j = 1; j < casters.size(); ++j) {
      auto c = scene::RayCaster::Create(*scene_);
      if (!c.ok()) {
        jobs = 1;
        break;
      }
      casters[j].emplace(std::move(*c));
    }
  if (jobs == 1) return BakeRun(todo.data(), todo.size(), caster_, out);
  // The events in runs, each one stretch of the spatial order, taken by whichever thread is free
  // (one part of the scene can cost far more than another, and one core can run slower than
  // another), each baked into a set of its own. The sets are added to `out` in the order of the
  // runs, as soon as every earlier one is in (so that few are held at once), and the result does
  // not depend on which thread baked which run.
  const std::vector<std::size_t> bounds = internal::RunBounds(todo.size(), static_cast<std::size_t>(jobs));
  const std::size_t runs = bounds.size() - 1;
  std::vector<AttentionSet> parts(runs);
  std::vector<BakeStats> stats(runs);
  std::vector<char> done(runs, 0);
  std::atomic<std::size_t> next{0};
  std::mutex merging;
  std::size_t merged = 0;
  BakeStats total;
  std::vector<std::thread> threads;
  for (std::size_t j = 0; j < static_cast<std::size_t>(jobs); ++j) {
    scene::RayCaster* c = j == 0 || !casters[j] ? caster_ : &*casters[j];
    threads.emplace_back([&, c] {
      for (std::size_t k = next++; k < runs; k = next++) {
        init(&parts[k]);
        const std::size_t first = bounds[k], last = bounds[k + 1];
        stats[k] = BakeRun(todo.data() + first, last - first, c, &parts[k]);
        const std::lock_guard<std::mutex> lock(merging);
        done[k] = 1;
        for (; merged < runs && done[merged]; ++merged) {
          *out += std::move(parts[merged]);
          parts[merged] = AttentionSet{};
          total += stats[merged];
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  return total;
}

BakeStats CpuBaker::BakeRun(const ViewingEvent* const* events, std::size_t count, scene::RayCaster* caster,
                            AttentionSet* out) const {
  const std::vector<scene::Target>& targets = targets_->targets;
  BakeStats stats;
  scene::SceneState state = scene::RestState(*scene_);
  if (caster && motion_) caster->Update(state);
  const AttentionModel& model = options_.model;
  const double k = model.cutoff_sigmas;
  const bool gaussian = model.kernel == Kernel::kGaussian3d;
  internal::DepthMap maps[2];
  const internal::Isa isa = internal::BestIsa();
  // Each target node's bounding sphere in the world, target by target (first[t] the first of
  // target t's nodes): once for a static scene, again for each event of a moving one.
  struct Sphere {
    Vec3d centre;
    double radius;
  };
  std::vector<Sphere> spheres;
  std::vector<std::size_t> first(targets.size());
  auto place = [&] {
    spheres.clear();
    for (std::size_t ti = 0; ti < targets.size(); ++ti) {
      first[ti] = spheres.size();
      const auto& [bc, br] = bounds_[static_cast<std::size_t>(targets[ti].mesh)];
      for (int node : targets[ti].nodes) {
        const scene::Mat4d& w = state.world_from_node[static_cast<std::size_t>(node)];
        const glm::dmat3 lin(w);
        spheres.push_back({Vec3d(w * glm::dvec4(bc, 1.0)),
                           br * std::max({glm::length(lin[0]), glm::length(lin[1]), glm::length(lin[2])})});
      }
    }
  };
  place();
  for (std::size_t ei = 0; ei < count; ++ei) {
    ReportAt(ei);
    const ViewingEvent& e = *events[ei];
    ++stats.events;
    internal::EventKernel ek;
    if (!internal::KernelOf(e, model, &ek)) continue;
    const Vec3d p = ek.p, centre = ek.centre, gaze = ek.gaze;
    const Vec3d* eyes = ek.eyes;
    const int n_eyes = ek.n_eyes;
    const double d = e.duration_s(), sigma = ek.sigma, along_coef = ek.along_coef, reach = ek.reach;
    if (motion_) {
      scene::Evaluate(*scene_, *motion_, e.start + e.duration / 2, &state);
      if (caster) caster->Update(state);
      place();
    }
    Visibility vis = options_.visibility;
    bool maps_built = false;
    const double cos_cut = std::cos(DegToRad(model.theta_deg * k));
    bool painted = false;
    for (std::size_t ti = 0; ti < targets.size(); ++ti) {
      const scene::Target& target = targets[ti];
      const TexelSurface& surf = *surfaces_[static_cast<std::size_t>(target.mesh)];
      if (surf.blocks.empty()) continue;
      AttentionTexture& tex = out->textures[ti];
      for (std::size_t ni = 0; ni < target.nodes.size(); ++ni) {
        const int node = target.nodes[ni];
        // Skip a node whose bounding sphere lies outside the kernel's support.
        const auto& [wc, wr] = spheres[first[ti] + ni];
        if (gaussian) {
          if (glm::distance(wc, p) > wr + reach) continue;
        } else {
          const Vec3d to_c = wc - centre;
          const double along = glm::dot(to_c, gaze);
          const double off = std::sqrt(std::max(0.0, glm::dot(to_c, to_c) - along * along));
          if (along + wr < 0 ||
              off - wr > std::max(0.0, along + wr) * std::tan(DegToRad(model.theta_deg * k)))
            continue;
        }
        const scene::Mat4d& w = state.world_from_node[static_cast<std::size_t>(node)];
        const glm::dmat3 lin(w);
        if (vis == Visibility::kShadowMap && !maps_built) {
          maps_built = true;
          for (int j = 0; j < n_eyes; ++j)
            if (!maps[j].Build(*caster, eyes[j], p, reach, options_.shadow_map_resolution,
                               options_.shadow_map_stride))
              vis = Visibility::kExact;
          if (vis == Visibility::kExact)
            ++stats.exact_fallbacks;
          else
            stats.shadow_maps += static_cast<std::size_t>(n_eyes);
        }
        const glm::dmat4 inv = glm::inverse(w);
        const double det = glm::determinant(lin);
        const double scale = std::cbrt(std::abs(det));
        const double flip = det < 0 ? -1.0 : 1.0;  // a mirroring transform turns the winding round
        const Vec3d pl = Vec3d(inv * glm::dvec4(p, 1.0));
        Vec3d el[2] = {Vec3d(0.0), Vec3d(0.0)};
        for (int j = 0; j < n_eyes; ++j) el[j] = Vec3d(inv * glm::dvec4(eyes[j], 1.0));
        // |x − p|² in the world from local differences: dᵀ G d with G = linᵀ lin.
        const glm::dmat3 G = glm::transpose(lin) * lin;
        const bool uniform =
            std::abs(G[0][1]) + std::abs(G[0][2]) + std::abs(G[1][2]) < 1e-12 * scale * scale &&
            std::abs(G[0][0] - G[1][1]) + std::abs(G[0][0] - G[2][2]) < 1e-12 * scale * scale;
        const double frob = std::sqrt(glm::dot(glm::dmat3(inv)[0], glm::dmat3(inv)[0]) +
                                      glm::dot(glm::dmat3(inv)[1], glm::dmat3(inv)[1]) +
                                      glm::dot(glm::dmat3(inv)[2], glm::dmat3(inv)[2]));
        const double local_reach = uniform ? reach / scale : reach * frob;
        // Each eye's map frame from the node's frame: q = B x + c, in float for the texel loop.
        struct EyeMap {
          internal::ShadowEye s;
          float nb[9];  // normals into the map frame: B's inverse transpose, row-major
          internal::DepthMap* map;
        } em[2];
        for (int j = 0; j < n_eyes; ++j) {
          internal::ShadowEye& se = em[j].s;
          se.e[0] = static_cast<float>(el[j].x), se.e[1] = static_cast<float>(el[j].y),
          se.e[2] = static_cast<float>(el[j].z);
          se.flip = static_cast<float>(flip), se.scale = static_cast<float>(scale);
          if (vis != Visibility::kShadowMap) continue;
          internal::DepthMap& m = maps[j];
          const glm::dmat3 R = glm::transpose(glm::dmat3(m.right, m.up, m.axis));
          const glm::dmat3 B = R * lin;
          const Vec3d c = R * (Vec3d(w[3]) - m.eye);
          const glm::dmat3 NB = glm::transpose(glm::inverse(B));
          for (int r = 0; r < 3; ++r) {
            for (int col = 0; col < 3; ++col) {
              se.b[3 * r + col] = static_cast<float>(B[col][r]);
              em[j].nb[3 * r + col] = static_cast<float>(NB[col][r]);
            }
            se.c[r] = static_cast<float>(c[r]);
          }
          se.to_px = static_cast<float>(0.5 * m.n / m.tan_half);
          se.half_n = 0.5f * static_cast<float>(m.n);
          se.footprint = static_cast<float>(2 * m.tan_half / m.n);
          se.n = m.n;
          em[j].map = &m;
        }
        const auto finv2s2 = static_cast<float>(1.0 / (2 * sigma * sigma));
        const auto fflip = static_cast<float>(flip);
        const Vec3f elf[2] = {Vec3f(el[0]), Vec3f(el[1])};
        // Whether point i faces an eye that sees it.
        auto visible = [&](std::size_t i) __attribute__((always_inline)) {
          const float x = surf.px[i], y = surf.py[i], z = surf.pz[i];
          bool seen = false;
          for (int j = 0; j < n_eyes && !seen; ++j) {
            const internal::ShadowEye& m = em[j].s;
            if (vis == Visibility::kShadowMap) {
              float r, bias;
              const std::int32_t px =
                  internal::ShadowPoint(m, x, y, z, surf.nx[i], surf.ny[i], surf.nz[i], &r, &bias);
              seen = px >= 0 && !(r > em[j].map->AtPixel(px) + bias);
              continue;
            }
            const float facing = internal::FacingEye(m, x, y, z, surf.nx[i], surf.ny[i], surf.nz[i]);
            if (!(facing > 0)) continue;  // a back face for this eye
            if (vis == Visibility::kExact) {
              ++stats.visibility_rays;
              if (caster->Occluded(eyes[j], Vec3d(w * glm::dvec4(x, y, z, 1.0)))) continue;
            }
            seen = true;
          }
          return seen;
        };
        // Adds `weight` at point i of a tile's data.
        auto add = [&](double* data, std::size_t i, double weight) __attribute__((always_inline)) {
          const std::uint32_t t = surf.texel[i];
          data[AttentionTexture::PlaceInBlock(t & 0xFFFF, t >> 16)] += weight;
          ++stats.texel_updates;
          painted = true;
        };
        if (gaussian) {
          // The line of sight in the node's frame: Δ_world · g = Δ_local · (linᵀ g).
          const Vec3d hl = glm::transpose(lin) * gaze;
          internal::Gaussian g;
          g.px = static_cast<float>(pl.x), g.py = static_cast<float>(pl.y), g.pz = static_cast<float>(pl.z);
          g.gxx = static_cast<float>(G[0][0]), g.gyy = static_cast<float>(G[1][1]),
          g.gzz = static_cast<float>(G[2][2]), g.gxy = static_cast<float>(2 * G[0][1]),
          g.gxz = static_cast<float>(2 * G[0][2]), g.gyz = static_cast<float>(2 * G[1][2]);
          g.hx = static_cast<float>(hl.x), g.hy = static_cast<float>(hl.y), g.hz = static_cast<float>(hl.z);
          g.coef = static_cast<float>(along_coef);
          g.cut2 = static_cast<float>(k * k * sigma * sigma);
          g.inv2s2 = finv2s2;
          g.round = uniform && along_coef == 0;
          const auto rl = static_cast<float>(local_reach);
          auto near = [&](const Vec3f& c, float radius) {
            const float dx = c.x - g.px, dy = c.y - g.py, dz = c.z - g.pz, r = radius + rl;
            return dx * dx + dy * dy + dz * dz <= r * r;
          };
          alignas(64) float weights[internal::kBlockTexels];
          alignas(64) std::int32_t lookup_pixel[internal::kBlockTexels];
          alignas(64) float lookup_r[internal::kBlockTexels], lookup_bias[internal::kBlockTexels];
          for (const TexelSurface::Tile& tile : surf.tiles) {
            if (!options_.whole_uv_space && !near(tile.centre, tile.radius)) continue;
            // A tile turned away from every eye is settled whole (its blocks within reach counted
            // as such); one that faces an eye all over settles that eye's facing for its blocks.
            Facing tile_facing[2] = {Facing::kMixed, Facing::kMixed};
            if (!options_.whole_uv_space) {
              bool all_back = true;
              for (int j = 0; j < n_eyes; ++j)
                all_back = (tile_facing[j] = FacingOf(tile, elf[j], fflip)) == Facing::kAwayAll && all_back;
              if (all_back) {
                for (std::uint32_t bi = tile.first_block; bi < tile.block_end; ++bi)
                  stats.blocks_whole += near(surf.blocks[bi].centre, surf.blocks[bi].radius);
                continue;
              }
            }
            for (std::uint32_t bi = tile.first_block; bi < tile.block_end; ++bi) {
              const TexelSurface::Block& block = surf.blocks[bi];
              if (!options_.whole_uv_space && !near(block.centre, block.radius)) continue;
              // Whole blocks first: turned away from every eye, nothing; facing an eye that sees
              // all of it, no texel needs a test of its own (asked only where a texel lies within
              // the cut). Where no eye sees it whole, the texels are tested one by one, and the
              // second eye's map is read (and cast) only for those the first does not see.
              Facing facing[2] = {Facing::kMixed, Facing::kMixed};
              int ask = -1;
              if (!options_.whole_uv_space) {
                bool all_back = true;
                for (int j = 0; j < n_eyes; ++j) {
                  const Facing f = facing[j] =
                      tile_facing[j] != Facing::kMixed ? tile_facing[j] : FacingOf(block, elf[j], fflip);
                  all_back = all_back && f == Facing::kAwayAll;
                  if (f == Facing::kTowardAll && ask < 0) ask = j;
                }
                if (all_back) {
                  ++stats.blocks_whole;
                  continue;
                }
              }
              // The weights of the block's 64 slots (0 in those no chart covers), and the mask of
              // those within the cut.
              const std::uint64_t inside = internal::GaussianWeights(
                  &surf.px[block.first], &surf.py[block.first], &surf.pz[block.first], g, weights, isa);
              if (!inside) continue;
              // The texture's block, on its way into cache while the visibility tests run.
              if (const double* values = tex.BlockIfAny(block.block))
                for (int line = 0; line < 8; ++line) __builtin_prefetch(values + 8 * line, 1);
              // Each eye the block faces in turn, until one sees it whole: facing it all, the block
              // is seen; facing it in part (across an edge of the surface), the texels that face it
              // are, without reading its map.
              bool all_seen = vis == Visibility::kNone && ask >= 0;
              int facing_seen = -1;
              if (vis == Visibility::kShadowMap && !options_.whole_uv_space)
                for (int j = 0; j < n_eyes && !all_seen; ++j) {
                  if (facing[j] == Facing::kAwayAll || (facing[j] == Facing::kMixed && facing_seen >= 0))
                    continue;
                  if (!Unoccluded(maps[j], em[j].s, em[j].nb, block, isa)) continue;
                  if (facing[j] == Facing::kTowardAll)
                    all_seen = true;
                  else
                    facing_seen = j;
                }
              ++(all_seen ? stats.blocks_whole : stats.blocks_per_texel);
              std::uint64_t seen = ~std::uint64_t{0};
              if (!all_seen) {
                // Texel by texel, those in the cut: against the depth maps, eye by eye while any is
                // unseen (the arithmetic eight texels a step, then one look-up each), else by rays
                // or facing alone. The unseen ones then weigh 0.
                std::uint64_t unseen = inside;
                seen = 0;
                const std::size_t f = block.first;
                if (vis == Visibility::kShadowMap) {
                  for (int j = 0; j < n_eyes && unseen; ++j) {
                    if (facing[j] == Facing::kAwayAll) continue;
                    if (j == facing_seen) {
                      seen |=
                          unseen & internal::FacingMask(&surf.px[f], &surf.py[f], &surf.pz[f], &surf.nx[f],
                                                        &surf.ny[f], &surf.nz[f], em[j].s, isa);
                      unseen &= ~seen;
                      continue;
                    }
                    internal::ShadowLookups(&surf.px[f], &surf.py[f], &surf.pz[f], &surf.nx[f], &surf.ny[f],
                                            &surf.nz[f], em[j].s, lookup_pixel, lookup_r, lookup_bias, isa);
                    for (std::uint64_t left = unseen; left; left &= left - 1) {
                      const int q = __builtin_ctzll(left);
                      const std::int32_t px = lookup_pixel[q];
                      if (px >= 0 && !(lookup_r[q] > em[j].map->AtPixel(px) + lookup_bias[q]))
                        seen |= left & -left;
                    }
                    unseen &= ~seen;
                  }
                } else {
                  for (std::uint64_t left = unseen; left; left &= left - 1)
                    if (visible(f + static_cast<std::size_t>(__builtin_ctzll(left)))) seen |= left & -left;
                }
                if (!seen) continue;
                for (std::uint64_t left = ~seen; left; left &= left - 1)
                  weights[__builtin_ctzll(left)] = 0.0f;
              }
              // The block's 64 texels are the 64 values of one block of the texture: one vector add.
              internal::AddScaled(weights, d, tex.BlockData(block.block), isa);
              stats.texel_updates += static_cast<std::size_t>(internal::Popcount(all_seen ? inside : seen));
              painted = true;
            }
          }
        } else {
          // The angular kernel: every texel within k·θ of the gaze direction, at any depth.
          const double inv2t2 = 1.0 / (2 * DegToRad(model.theta_deg) * DegToRad(model.theta_deg));
          for (std::size_t i = 0; i < surf.slots(); ++i) {
            if (!surf.Covered(i)) continue;
            const Vec3d x = Vec3d(w * glm::dvec4(surf.px[i], surf.py[i], surf.pz[i], 1.0));
            const Vec3d v = glm::normalize(x - centre);
            if (glm::dot(v, gaze) < cos_cut) continue;
            if (!visible(i)) continue;
            const double a = AngleBetween(v, gaze);
            const std::uint32_t t = surf.texel[i];
            add(tex.BlockData(tex.BlockOf(static_cast<int>(t & 0xFFFF), static_cast<int>(t >> 16))), i,
                d * std::exp(-a * a * inv2t2));
          }
        }
      }
    }
    if (maps_built)
      for (int j = 0; j < n_eyes; ++j) stats.shadow_rays += maps[j].rays, maps[j].rays = 0;
    stats.baked += painted;
  }
  ReportEnd(count);
  return stats;
}

}  // namespace regard::heatmap
