// An Attention Texture: attention (seconds of looking, spread by the attention model) per texel of a
// target's UV space, res × res, row 0 at v = 0. Storage comes in 8 × 8 blocks of texels (64
// values, row-major, 512 bytes) allocated on first touch, so memory grows with the attended area,
// not with the number or size of targets, and a baker writes a block's texels with vector adds.
// Values are summed in double: ten million events on one texel keep 1e-15 relative precision
// (float32 textures lose digits after about a million). Blocks come from a pool of 2 MB chunks
// shared by all textures (transparent huge pages where the system offers them), so that a bake
// touching hundreds of thousands of blocks takes a few page faults rather than one per 4 KB. A chunk
// whose last block is freed stays with the pool (up to 1 GB of them) for the textures of the next
// bake, which then take no page faults at all (on virtual machines that hand freed memory back to
// their host, a first touch costs ~2 ms per MB); ReleaseFreeBlocks gives that memory back to the
// system.
#pragma once

#include <cstdint>
#include <vector>

namespace regard::heatmap {

class AttentionTexture {
 public:
  static constexpr int kBlock = 8, kBlockValues = kBlock * kBlock;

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
  // The block holding texel (x, y) (row-major, blocks_per_side() a row), and the texel's place in it.
  std::size_t BlockOf(int x, int y) const {
    return static_cast<std::size_t>(y / kBlock) * static_cast<std::size_t>(blocks_per_side_) +
           static_cast<std::size_t>(x / kBlock);
  }
  static std::size_t PlaceInBlock(std::uint32_t x, std::uint32_t y) {
    constexpr auto b = static_cast<std::uint32_t>(kBlock);  // unsigned: masks
    return (y % b) * b + x % b;
  }
  double At(int x, int y) const;
  // Block b's 64 values (PlaceInBlock), allocated (zero) on first use.
  double* BlockData(std::size_t b) {
    if (__builtin_expect(blocks_.empty(), 0)) blocks_.assign(block_count(), nullptr);
    double*& block = blocks_[b];
    if (!block) block = NewBlock();
    return block;
  }
  // Block b's values, or null where nothing was added to it.
  const double* BlockIfAny(std::size_t b) const { return blocks_.empty() ? nullptr : blocks_[b]; }
  int blocks_per_side() const { return blocks_per_side_; }
  std::size_t block_count() const {
    return static_cast<std::size_t>(blocks_per_side_) * static_cast<std::size_t>(blocks_per_side_);
  }
  // Adds another texture of the same resolution (a sum over viewers or subgroups).
  AttentionTexture& operator+=(const AttentionTexture& other);
  // The same, taking over `other`'s blocks where this texture has none (no copy); `other` is left
  // empty of blocks.
  AttentionTexture& operator+=(AttentionTexture&& other);

  double Sum() const;
  double Max() const;
  std::size_t blocks_allocated() const;
  std::size_t bytes() const;  // memory held by the blocks
  // The whole raster as float32, row-major from v = 0.
  std::vector<float> ToFloat() const;

  // The memory of freed blocks that the pool keeps for the next textures, and giving it back to the
  // system (returns the bytes given back). Blocks in use are not affected.
  static std::size_t FreeBlockBytes();
  static std::size_t ReleaseFreeBlocks();

 private:
  static double* NewBlock();  // zeroed
  void FreeBlocks();          // every block back to the pool
  int resolution_ = 0, blocks_per_side_ = 0;
  std::vector<double*> blocks_;  // empty until the first touch, then one per block (null: none)
};

}  // namespace regard::heatmap
