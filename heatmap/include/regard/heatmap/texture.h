// An Attention Texture: attention (seconds of looking, spread by the attention model) per texel of a
// target's UV space, res × res, row 0 at v = 0. Storage comes in 32 × 32 tiles allocated on first
// touch, so memory grows with the attended area, not with the number or size of targets. Within a
// tile, texels lie in 8 × 8 blocks (16 blocks row-major, each 64 values row-major), so that the 64
// texels of a block are one run of memory (a baker writes them with vector adds). Values are
// summed in double: ten million events on one texel keep 1e-15 relative precision (float32 textures
// lose digits after about a million). Tiles come from a pool of 2 MB chunks shared by all textures
// (transparent huge pages where the system offers them), so that a bake touching thousands of tiles
// takes a few page faults rather than one per 4 KB. A chunk whose last tile is freed stays with the
// pool (up to 1 GB of them) for the textures of the next bake, which then take no page faults at
// all (on virtual machines that hand freed memory back to their host, a first touch costs ~1.5 ms
// per MB); ReleaseFreeTiles gives that memory back to the system.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

namespace regard::heatmap {

class AttentionTexture {
 public:
  static constexpr int kTile = 32, kBlock = 8;

  AttentionTexture() = default;
  explicit AttentionTexture(int resolution);
  AttentionTexture(const AttentionTexture& other);
  AttentionTexture& operator=(const AttentionTexture& other);
  AttentionTexture(AttentionTexture&&) noexcept = default;
  AttentionTexture& operator=(AttentionTexture&&) noexcept = default;

  int resolution() const { return resolution_; }
  void Add(int x, int y, double value) {
    TileData(TileOf(x, y))[PlaceInTile(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))] +=
        value;
  }
  // The tile holding texel (x, y), and the texel's place in it.
  std::size_t TileOf(int x, int y) const {
    return static_cast<std::size_t>(y / kTile) * static_cast<std::size_t>(tiles_per_side_) +
           static_cast<std::size_t>(x / kTile);
  }
  static std::size_t PlaceInTile(std::uint32_t x, std::uint32_t y) {
    constexpr auto t = static_cast<std::uint32_t>(kTile), b = static_cast<std::uint32_t>(kBlock);
    // Unsigned: masks and shifts.
    return ((y % t / b) * (t / b) + x % t / b) * (b * b) + (y % b) * b + x % b;
  }
  double At(int x, int y) const;
  // Tile t (row-major, tiles_per_side() a row): 32 × 32 values in blocks (PlaceInTile), allocated on
  // first use.
  double* TileData(std::size_t t) {
    TilePtr& tile = tiles_[t];
    if (!tile) tile = NewTile();
    return tile->data();
  }
  int tiles_per_side() const { return tiles_per_side_; }
  // Adds another texture of the same resolution (a sum over viewers or subgroups).
  AttentionTexture& operator+=(const AttentionTexture& other);
  // The same, taking over `other`'s tiles where this texture has none (no copy); `other` is left
  // empty of tiles.
  AttentionTexture& operator+=(AttentionTexture&& other);

  double Sum() const;
  double Max() const;
  std::size_t tiles_allocated() const;
  std::size_t bytes() const;  // memory held by the tiles
  // The whole raster as float32, row-major from v = 0.
  std::vector<float> ToFloat() const;

  // The memory of freed tiles that the pool keeps for the next textures, and giving it back to the
  // system (returns the bytes given back). Tiles in use are not affected.
  static std::size_t FreeTileBytes();
  static std::size_t ReleaseFreeTiles();

 private:
  using Tile = std::array<double, kTile * kTile>;
  struct FreeTile {
    void operator()(Tile* t) const;  // back to the pool
  };
  using TilePtr = std::unique_ptr<Tile, FreeTile>;
  static TilePtr NewTile();  // zeroed
  int resolution_ = 0, tiles_per_side_ = 0;
  std::vector<TilePtr> tiles_;
};

}  // namespace regard::heatmap
