#include "regard/heatmap/texture.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <mutex>
#include <new>
#include <utility>
#include <vector>

#include "regard/core/status.h"
#include "texture_blocks.h"

namespace regard::heatmap {
namespace {

// Blocks in 2 MB chunks aligned to 2 MB (a huge page where transparent huge pages are on), shared
// by all textures. A chunk's first slot holds its header; the other 4,095 are blocks, handed out
// in order (fresh from the system, hence zero) and then from the chunk's list of freed ones (zeroed
// again). A chunk whose blocks are all freed is kept for the next bake (up to kKeep of them), and
// hands its blocks out in order again (zeroed, but without following a list through cold memory);
// its blocks then cost a memset instead of the system's page faults. ReleaseFreeBlocks returns them.
class BlockPool {
 public:
  static constexpr std::size_t kChunk = 2u << 20, kSlot = sizeof(double) * internal::TextureBlocks::kBlockValues,
                               kSlots = kChunk / kSlot, kKeep = 512;

  static BlockPool& Get() {
    static BlockPool* pool = new BlockPool;  // never destroyed: blocks may outlive static objects
    return *pool;
  }

  double* Allocate() {
    Chunk* c = nullptr;
    void* slot = nullptr;
    bool fresh = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (open_.empty()) {
        if (empty_.empty()) {
          c = NewChunk();
        } else {
          c = empty_.back();  // the last emptied: the likeliest still in cache
          empty_.pop_back();
        }
        open_.push_back(c);
      }
      c = open_.back();
      if (c->free_list) {
        slot = c->free_list;
        c->free_list = *static_cast<void**>(slot);
      } else {
        slot = reinterpret_cast<char*>(c) + kSlot * c->bumped++;
        fresh = c->zero;
      }
      if (++c->live == kSlots - 1) open_.pop_back();  // full
    }
    if (!fresh) std::memset(slot, 0, kSlot);
    return static_cast<double*>(slot);
  }

  // Every non-null slot of `slots` back to its chunk, under one lock.
  void Free(double* const* slots, std::size_t count) {
    std::vector<Chunk*> unmap;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (std::size_t i = 0; i < count; ++i) {
        void* slot = slots[i];
        if (!slot) continue;
        auto* c = reinterpret_cast<Chunk*>(reinterpret_cast<std::uintptr_t>(slot) & ~(kChunk - 1));
        *static_cast<void**>(slot) = c->free_list;
        c->free_list = slot;
        if (c->live-- == kSlots - 1) open_.push_back(c);  // was full: open again
        if (c->live == 0) {
          open_.erase(std::find(open_.begin(), open_.end(), c));
          c->bumped = 1, c->free_list = nullptr, c->zero = false;  // in order again, from the start
          if (empty_.size() < kKeep)
            empty_.push_back(c);
          else
            unmap.push_back(c);
        }
      }
    }
    for (Chunk* c : unmap) munmap(c, kChunk);
  }

  std::size_t Release() {
    std::vector<Chunk*> chunks;
    {
      std::lock_guard<std::mutex> lock(mu_);
      chunks.swap(empty_);
    }
    for (Chunk* c : chunks) munmap(c, kChunk);
    return chunks.size() * kChunk;
  }

  std::size_t Kept() {
    std::lock_guard<std::mutex> lock(mu_);
    return empty_.size() * kChunk;
  }

 private:
  struct Chunk {
    std::size_t live = 0, bumped = 1;  // slot 0 is this header
    void* free_list = nullptr;
    bool zero = true;  // the slots from `bumped` on hold zeros (a chunk fresh from the system)
  };
  static_assert(sizeof(Chunk) <= kSlot);

  static Chunk* NewChunk() {
    // Twice the size, then trimmed to the aligned 2 MB inside.
    void* raw = mmap(nullptr, 2 * kChunk, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (raw == MAP_FAILED) throw std::bad_alloc();
    const auto begin = reinterpret_cast<std::uintptr_t>(raw);
    const std::uintptr_t aligned = (begin + kChunk - 1) & ~(kChunk - 1);
    if (aligned > begin) munmap(raw, aligned - begin);
    if (aligned + kChunk < begin + 2 * kChunk)
      munmap(reinterpret_cast<void*>(aligned + kChunk), begin + 2 * kChunk - (aligned + kChunk));
    void* chunk = reinterpret_cast<void*>(aligned);
#ifdef MADV_HUGEPAGE
    madvise(chunk, kChunk, MADV_HUGEPAGE);  // a hint: without huge pages, 4 KB ones
#endif
    return new (chunk) Chunk;
  }

  std::mutex mu_;
  std::vector<Chunk*> open_;   // chunks with a slot to hand out
  std::vector<Chunk*> empty_;  // chunks with no block in use, kept for the next ones
};

constexpr std::size_t kValues = internal::TextureBlocks::kBlockValues;

}  // namespace

std::size_t AttentionTexture::ReleaseFreeBlocks() { return BlockPool::Get().Release(); }

std::size_t AttentionTexture::FreeBlockBytes() { return BlockPool::Get().Kept(); }

double* AttentionTexture::NewBlock() { return BlockPool::Get().Allocate(); }

AttentionTexture::Tile* AttentionTexture::NewTile() { return new Tile; }

void AttentionTexture::FreeBlocks() {
  if (tiles_.empty()) return;  // never touched, or moved from: no table, and no need of the pool's lock
  std::vector<double*> blocks;
  for (Tile* tile : tiles_)
    if (tile) blocks.insert(blocks.end(), std::begin(tile->blocks), std::end(tile->blocks));
  BlockPool::Get().Free(blocks.data(), blocks.size());  // the nulls among them are passed over
  for (Tile* tile : tiles_) delete tile;
  tiles_ = {};
}

AttentionTexture::AttentionTexture(int resolution) : resolution_(resolution) { REGARD_CHECK(resolution > 0); }

AttentionTexture::~AttentionTexture() { FreeBlocks(); }

AttentionTexture::AttentionTexture(const AttentionTexture& o) : resolution_(o.resolution_) { *this += o; }

AttentionTexture& AttentionTexture::operator=(const AttentionTexture& o) {
  if (this != &o) *this = AttentionTexture(o);
  return *this;
}

AttentionTexture::AttentionTexture(AttentionTexture&& o) noexcept
    : resolution_(std::exchange(o.resolution_, 0)), tiles_(std::exchange(o.tiles_, {})) {}

AttentionTexture& AttentionTexture::operator=(AttentionTexture&& o) noexcept {
  if (this != &o) {
    FreeBlocks();
    resolution_ = std::exchange(o.resolution_, 0);
    tiles_ = std::exchange(o.tiles_, {});
  }
  return *this;
}

double AttentionTexture::At(int x, int y) const {
  const double* block = BlockIfAny(BlockOf(x, y));
  return block ? block[PlaceInBlock(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))] : 0.0;
}

AttentionTexture& AttentionTexture::operator+=(const AttentionTexture& o) {
  REGARD_CHECK(o.resolution_ == resolution_);
  o.ForEachBlock([&](std::size_t b, const double* from) {
    double* to = BlockData(b);
    for (std::size_t k = 0; k < kValues; ++k) to[k] += from[k];
  });
  return *this;
}

AttentionTexture& AttentionTexture::operator+=(AttentionTexture&& o) {
  if (&o == this) return *this += static_cast<const AttentionTexture&>(o);  // doubles every value
  REGARD_CHECK(o.resolution_ == resolution_);
  if (tiles_.empty()) {
    tiles_.swap(o.tiles_);
    return *this;
  }
  for (std::size_t t = 0; t < o.tiles_.size(); ++t) {
    Tile*& from = o.tiles_[t];
    if (!from) continue;
    Tile*& to = tiles_[t];
    if (!to) {  // the whole tile
      to = std::exchange(from, nullptr);
      continue;
    }
    for (std::size_t k = 0; k < kTileBlocks; ++k) {
      double*& a = to->blocks[k];
      double*& b = from->blocks[k];
      if (!b) continue;
      if (!a) {
        a = std::exchange(b, nullptr);
        continue;
      }
      for (std::size_t i = 0; i < kValues; ++i) a[i] += b[i];
    }
  }
  o.FreeBlocks();  // those both held
  return *this;
}

double AttentionTexture::Sum() const {
  double s = 0;
  ForEachBlock([&](std::size_t, const double* b) {
    for (std::size_t k = 0; k < kValues; ++k) s += b[k];
  });
  return s;
}

double AttentionTexture::Max() const {
  double m = 0;
  ForEachBlock([&](std::size_t, const double* b) { m = std::max(m, *std::max_element(b, b + kValues)); });
  return m;
}

std::size_t AttentionTexture::blocks_allocated() const {
  std::size_t n = 0;
  ForEachBlock([&](std::size_t, const double*) { ++n; });
  return n;
}

std::size_t AttentionTexture::bytes() const {
  const auto tables = static_cast<std::size_t>(std::count_if(tiles_.begin(), tiles_.end(),
                                                             [](const Tile* t) { return t != nullptr; })) *
                          sizeof(Tile) +
                      tiles_.size() * sizeof(Tile*);
  return blocks_allocated() * kValues * sizeof(double) + tables;
}

std::vector<float> AttentionTexture::ToFloat() const {
  const auto res = static_cast<std::size_t>(resolution_);
  const auto per_side = static_cast<std::size_t>(tiles_per_side());
  constexpr auto kB = static_cast<std::size_t>(kBlock), kT = static_cast<std::size_t>(kTile);
  std::vector<float> out(res * res, 0.0f);
  ForEachBlock([&](std::size_t b, const double* block) {
    const std::size_t t = b / kTileBlocks, k = b % kTileBlocks;
    const std::size_t x0 = t % per_side * kT + k % (kT / kB) * kB,
                      y0 = t / per_side * kT + k / (kT / kB) * kB;
    for (std::size_t y = y0; y < std::min(res, y0 + kB); ++y)
      for (std::size_t x = x0; x < std::min(res, x0 + kB); ++x)
        out[y * res + x] = static_cast<float>(block[(y - y0) * kB + (x - x0)]);
  });
  return out;
}

}  // namespace regard::heatmap
