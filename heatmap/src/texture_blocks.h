// The block layout of an Attention Texture (internal to heatmap/): what the bakers and the texel
// surfaces write and address through. A texture's texels are held in blocks of 8 × 8 (64 doubles,
// row-major), found through tiles of 4 × 4 blocks; a block's address is its tile (row-major) · 16
// plus its place in the tile (row-major).
#pragma once

#include <cstddef>
#include <cstdint>

#include "regard/heatmap/texture.h"

namespace regard::heatmap::internal {

struct TextureBlocks {
  static constexpr int kBlock = AttentionTexture::kBlock;              // texels a side of a block
  static constexpr int kBlockValues = AttentionTexture::kBlockValues;  // 64
  static constexpr int kTile = AttentionTexture::kTile;                // texels a side of a tile
  static constexpr int kTileBlocks = AttentionTexture::kTileBlocks;    // 16

  // The address of the block holding texel (x, y) in a texture `resolution` texels a side.
  static std::size_t Address(std::uint32_t x, std::uint32_t y, int resolution) {
    return AttentionTexture::BlockAddress(x, y, resolution);
  }
  static std::size_t Of(const AttentionTexture& t, int x, int y) { return t.BlockOf(x, y); }
  // Texel (x, y)'s place among its block's 64 values.
  static std::size_t PlaceInBlock(std::uint32_t x, std::uint32_t y) {
    return AttentionTexture::PlaceInBlock(x, y);
  }
  // The 64 values of the block at address b, allocated (zero) on first use.
  static double* Data(AttentionTexture& t, std::size_t b) { return t.BlockData(b); }
  // The block's values, or null where nothing was added to it.
  static const double* IfAny(const AttentionTexture& t, std::size_t b) { return t.BlockIfAny(b); }
  static int TilesPerSide(const AttentionTexture& t) { return t.tiles_per_side(); }
};

}  // namespace regard::heatmap::internal
