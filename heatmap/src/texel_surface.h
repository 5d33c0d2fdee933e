// The surface points behind a target mesh's texels (internal to heatmap/: the CPU baker bakes on
// them, the GL baker and the renderers take their coverage masks from them).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "regard/heatmap/bake.h"
#include "regard/scene/scene.h"
#include "texture_blocks.h"

namespace regard::heatmap::internal {

// The surface points behind a target mesh's texels, in the mesh's own frame, as flat arrays: tile
// by tile (32 × 32 texels), the 8 × 8 blocks of a tile row-major, each block with a bounding sphere
// (and each tile one around its blocks), so that a bake visits only blocks within reach of the point
// of regard. A block's texels are one block of the Attention Texture, written with one vector add.
struct TexelSurface {
  static constexpr int kBlock = TextureBlocks::kBlock, kTile = 32;
  int resolution = 0, tiles_per_side = 0;
  // 64 slots a block, one per texel in the order of the texture block's memory (row-major), so
  // that a block's points are read 64 at a time and its values added as 64 consecutive doubles:
  // the texel centre's surface point (mesh frame, metres) and the triangle's unit normal
  // there (counter-clockwise front); NaN in the slots of texels no chart covers (their Gaussian
  // weight is 0, and they face no eye).
  std::vector<float> px, py, pz;
  std::vector<float> nx, ny, nz;
  std::vector<std::uint32_t> texel;  // each slot's texel: y << 16 | x
  std::size_t texels = 0;            // the covered texels
  // Texel centres that a later triangle also covers (overlapping UVs: the first triangle keeps the
  // texel, the later one's surface there gets none), and triangles of zero area left out.
  std::size_t overlapped = 0, degenerate = 0;
  struct Block {
    Vec3f centre;
    float radius;
    std::uint32_t first;    // its slots [first, first + 64)
    std::uint32_t block;    // the texture's block it writes to (TextureBlocks::Address)
    std::uint64_t covered;  // bit q: slot first + q is a covered texel
    Vec3f axis;             // the mean normal
    // The cosine and sine of the largest angle of a normal from the axis (cosine ≤ 0: π/2 or more).
    float cos_spread, sin_spread;
  };
  struct Tile {
    Vec3f centre;
    float radius;
    std::uint32_t first_block, block_end;
    Vec3f axis;  // the mean normal, and the spread of its texels' normals about it, as a block's
    float cos_spread, sin_spread;
  };
  std::vector<Block> blocks;  // the non-empty blocks, tile by tile
  std::vector<Tile> tiles;    // the non-empty tiles
  std::size_t slots() const { return texel.size(); }
  bool Covered(std::size_t slot) const { return blocks[slot / 64].covered >> (slot % 64) & 1; }
  std::size_t bytes() const;
};

// The mesh's surface area (m², its own frame) and the share of UV set `uv_set`'s space its triangles
// cover, clamped to [1e-6, 1].
std::pair<double, double> MeshAreas(const scene::Mesh& mesh, int uv_set);

// The automatic resolution (BakeOptions::resolution = 0) of a mesh: √(area / UV share) / (σ/2) with
// σ = near_m · tan θ, rounded up to a power of two and clamped to [16, max_resolution].
int AutoResolution(const scene::Mesh& mesh, const BakeOptions& options);

// Every texel centre covered by the mesh's UV set; where UVs overlap, the first triangle wins.
TexelSurface BuildTexelSurface(const scene::Mesh& mesh, int resolution, int uv_set = 0);
// The surface's texels as a mask, resolution², row-major: 1 where a chart covers the texel, 0 in
// the gutters (the mask of seam dilation).
std::vector<std::uint8_t> CoverageOf(const TexelSurface& surface);
// A sphere about the mean of the covered texels' points that holds them all (mesh frame, metres);
// radius 0 for a surface without texels.
std::pair<Vec3d, double> BoundingSphere(const TexelSurface& surface);

}  // namespace regard::heatmap::internal
