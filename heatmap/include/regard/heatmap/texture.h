// An Attention Texture: attention (seconds of looking, spread by the attention model) per texel of a
// target's UV space, res × res, row 0 at v = 0. Values are summed in double: ten million events on
// one texel keep 1e-15 relative precision (float32 textures lose digits after about a million).
// Storage grows with the attended area, not with the number or size of targets: texels are held
// in blocks allocated on first touch (what a baker writes with vector adds; the layout is internal
// to heatmap/, src/texture_blocks.h), from a pool shared by all textures that keeps freed memory
// (up to 1 GB) for the next bake; ReleaseFreeBlocks gives it back to the system.
#pragma once

#include <cstdint>
#include <vector>

namespace regard::heatmap {

namespace internal {
struct TextureBlocks;
}

class AttentionTexture {
 public:
  AttentionTexture() = default;
  explicit AttentionTexture(int resolution);
  ~AttentionTexture();
  AttentionTexture(const AttentionTexture& other);
  AttentionTexture& operator=(const AttentionTexture& other);
  AttentionTexture(AttentionTexture&& other) noexcept;
  AttentionTexture& operator=(AttentionTexture&& other) noexcept;

  int resolution() const { return resolution_; }
  void Add(int x, int y, double value) {
    BlockData(BlockOf(x, y))[PlaceInBlock(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))] +=
        value;
  }
  double At(int x, int y) const;
  // Adds another texture of the same resolution (a sum over viewers or subgroups).
  AttentionTexture& operator+=(const AttentionTexture& other);
  // The same, taking over `other`'s blocks where this texture has none (no copy); `other` is left
  // empty of blocks.
  AttentionTexture& operator+=(AttentionTexture&& other);

  double Sum() const;
  double Max() const;
  std::size_t blocks_allocated() const;
  std::size_t bytes() const;  // memory held by the blocks and their tiles' tables
  // The whole raster as float32, row-major from v = 0.
  std::vector<float> ToFloat() const;

  // The memory of freed blocks that the pool keeps for the next textures, and giving it back to the
  // system (returns the bytes given back). Blocks in use are not affected.
  static std::size_t FreeBlockBytes();
  static std::size_t ReleaseFreeBlocks();

 private:
  friend struct internal::TextureBlocks;
  // Blocks of 8 × 8 texels (64 values, row-major, 512 bytes), found through tiles of 4 × 4 blocks
  // (32 × 32 texels): a texture holds one pointer a tile, and a tile touched holds 16 block
  // pointers, so that the table grows with the attended area too (a flat table of blocks would take
  // 32 MB for a 16384² texture touched once). Blocks come from a pool of 2 MB chunks (transparent
  // huge pages where the system offers them), so that a bake touching hundreds of thousands of
  // blocks takes a few page faults rather than one per 4 KB; a chunk whose last block is freed stays
  // with the pool for the next bake's textures, which then take no page faults at all (on virtual
  // machines that hand freed memory back to their host, a first touch costs ~2 ms per MB).
  static constexpr int kBlock = 8, kBlockValues = kBlock * kBlock;
  static constexpr int kTile = 32, kTileBlocks = 16;
  // The address of the block holding texel (x, y) in a texture of `resolution` texels a side: its
  // tile (row-major, tiles_per_side() a row) · 16 + its place in the tile (row-major); and the
  // texel's place in its block (row-major).
  static std::size_t BlockAddress(std::uint32_t x, std::uint32_t y, int resolution) {
    constexpr auto t = static_cast<std::uint32_t>(kTile), b = static_cast<std::uint32_t>(kBlock);
    const auto tiles_per_side = static_cast<std::size_t>((resolution + kTile - 1) / kTile);
    return ((y / t) * tiles_per_side + x / t) * kTileBlocks + (y % t / b) * (t / b) + x % t / b;
  }
  std::size_t BlockOf(int x, int y) const {
    return BlockAddress(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y), resolution_);
  }
  static std::size_t PlaceInBlock(std::uint32_t x, std::uint32_t y) {
    constexpr auto b = static_cast<std::uint32_t>(kBlock);  // unsigned: masks
    return (y % b) * b + x % b;
  }
  // The 64 values (PlaceInBlock) of the block at address b, allocated (zero) on first use.
  double* BlockData(std::size_t b) {
    if (__builtin_expect(tiles_.empty(), 0)) tiles_.assign(tile_count(), nullptr);
    Tile*& tile = tiles_[b / kTileBlocks];
    if (__builtin_expect(!tile, 0)) tile = NewTile();
    double*& block = tile->blocks[b % kTileBlocks];
    if (!block) block = NewBlock();
    return block;
  }
  // The block's values, or null where nothing was added to it.
  const double* BlockIfAny(std::size_t b) const {
    if (tiles_.empty()) return nullptr;
    const Tile* tile = tiles_[b / kTileBlocks];
    return tile ? tile->blocks[b % kTileBlocks] : nullptr;
  }
  int tiles_per_side() const { return (resolution_ + kTile - 1) / kTile; }
  std::size_t tile_count() const {
    return static_cast<std::size_t>(tiles_per_side()) * static_cast<std::size_t>(tiles_per_side());
  }
  struct Tile {
    double* blocks[kTileBlocks] = {};  // null: none yet
  };
  static Tile* NewTile();
  static double* NewBlock();  // zeroed
  void FreeBlocks();          // every block back to the pool, and the tiles' tables
  // Calls f(address, values) for each block allocated, in address order.
  template <class F>
  void ForEachBlock(F&& f) const {
    for (std::size_t t = 0; t < tiles_.size(); ++t)
      if (const Tile* tile = tiles_[t])
        for (std::size_t k = 0; k < kTileBlocks; ++k)
          if (tile->blocks[k]) f(t * kTileBlocks + k, static_cast<const double*>(tile->blocks[k]));
  }
  int resolution_ = 0;
  std::vector<Tile*> tiles_;  // empty until the first touch, then one per tile (null: none)
};

}  // namespace regard::heatmap
