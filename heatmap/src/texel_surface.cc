#include "texel_surface.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "block_kernel.h"
#include "regard/scene/uv_raster.h"

namespace regard::heatmap {

double TexelArea(const scene::Mesh& mesh, int resolution, int uv_set) {
  const auto [area, uv_area] = internal::MeshAreas(mesh, uv_set);
  return area / uv_area / (static_cast<double>(resolution) * resolution);
}

namespace internal {

std::pair<double, double> MeshAreas(const scene::Mesh& m, int uv_set) {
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

int AutoResolution(const scene::Mesh& m, const BakeOptions& o) {
  const auto [area, uv_area] = MeshAreas(m, o.uv_set);
  const double texel = 0.5 * o.near_m * std::tan(DegToRad(o.model.theta_deg));
  const double need = std::sqrt(area / uv_area) / texel;
  int res = 16;
  while (res < o.max_resolution && res < need) res *= 2;
  return std::min(res, o.max_resolution);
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
    return tile << 10 | block << 6 | TextureBlocks::PlaceInBlock(x, y);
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
                          static_cast<std::uint32_t>(TextureBlocks::Address(bx, by, res)), covered,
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

std::vector<std::uint8_t> CoverageOf(const TexelSurface& s) {
  std::vector<std::uint8_t> out(static_cast<std::size_t>(s.resolution) * s.resolution, 0);
  for (std::size_t i = 0; i < s.slots(); ++i)
    if (s.Covered(i))
      out[static_cast<std::size_t>(s.texel[i] >> 16) * s.resolution + (s.texel[i] & 0xFFFF)] = 1;
  return out;
}

std::pair<Vec3d, double> BoundingSphere(const TexelSurface& s) {
  Vec3d c(0.0);
  for (std::size_t i = 0; i < s.slots(); ++i)
    if (s.Covered(i)) c += Vec3d(s.px[i], s.py[i], s.pz[i]);
  if (s.texels) c /= static_cast<double>(s.texels);
  double r = 0;
  for (std::size_t i = 0; i < s.slots(); ++i)
    if (s.Covered(i)) r = std::max(r, glm::distance(Vec3d(s.px[i], s.py[i], s.pz[i]), c));
  return {c, r};
}

}  // namespace internal
}  // namespace regard::heatmap
