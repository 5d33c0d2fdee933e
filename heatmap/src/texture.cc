#include "regard/heatmap/texture.h"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <new>
#include <vector>

#include "regard/core/status.h"

namespace regard::heatmap {
namespace {

// Tiles in 2 MB chunks aligned to 2 MB (a huge page where transparent huge pages are on), shared by
// all textures. A chunk's first slot holds its header; the other 255 are tiles, handed out first in
// order (fresh from the system, hence zero) and then from the chunk's list of freed ones (zeroed
// again). A chunk whose tiles are all freed is kept for the next bake (up to kKeep of them), whose
// tiles then cost a memset instead of the system's page faults; ReleaseFreeTiles returns them.
class TilePool {
 public:
  static constexpr std::size_t kChunk = 2u << 20,
                               kSlot = sizeof(double) * AttentionTexture::kTile * AttentionTexture::kTile,
                               kSlots = kChunk / kSlot, kKeep = 512;

  static TilePool& Get() {
    static TilePool* pool = new TilePool;  // never destroyed: tiles may outlive static objects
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
        fresh = true;
      }
      if (++c->live == kSlots - 1) open_.pop_back();  // full
    }
    if (!fresh) std::memset(slot, 0, kSlot);
    return static_cast<double*>(slot);
  }

  void Free(void* slot) {
    auto* c = reinterpret_cast<Chunk*>(reinterpret_cast<std::uintptr_t>(slot) & ~(kChunk - 1));
    Chunk* unmap = nullptr;
    {
      std::lock_guard<std::mutex> lock(mu_);
      *static_cast<void**>(slot) = c->free_list;
      c->free_list = slot;
      if (c->live-- == kSlots - 1) open_.push_back(c);  // was full: open again
      if (c->live == 0) {
        open_.erase(std::find(open_.begin(), open_.end(), c));
        if (empty_.size() < kKeep)
          empty_.push_back(c);
        else
          unmap = c;
      }
    }
    if (unmap) munmap(unmap, kChunk);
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
  };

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
  std::vector<Chunk*> empty_;  // chunks with no tile in use, kept for the next ones
};

}  // namespace

void AttentionTexture::FreeTile::operator()(Tile* t) const { TilePool::Get().Free(t); }

std::size_t AttentionTexture::ReleaseFreeTiles() { return TilePool::Get().Release(); }

std::size_t AttentionTexture::FreeTileBytes() { return TilePool::Get().Kept(); }

AttentionTexture::TilePtr AttentionTexture::NewTile() {
  static_assert(sizeof(Tile) == TilePool::kSlot);
  return TilePtr(reinterpret_cast<Tile*>(TilePool::Get().Allocate()));
}

AttentionTexture::AttentionTexture(int resolution)
    : resolution_(resolution), tiles_per_side_((resolution + kTile - 1) / kTile) {
  REGARD_CHECK(resolution > 0);
  tiles_.resize(static_cast<std::size_t>(tiles_per_side_) * tiles_per_side_);
}

AttentionTexture::AttentionTexture(const AttentionTexture& o)
    : resolution_(o.resolution_), tiles_per_side_(o.tiles_per_side_) {
  tiles_.resize(o.tiles_.size());
  for (std::size_t i = 0; i < tiles_.size(); ++i)
    if (o.tiles_[i]) tiles_[i] = NewTile(), *tiles_[i] = *o.tiles_[i];
}

AttentionTexture& AttentionTexture::operator=(const AttentionTexture& o) {
  if (this != &o) *this = AttentionTexture(o);
  return *this;
}

double AttentionTexture::At(int x, int y) const {
  const TilePtr& tile = tiles_[TileOf(x, y)];
  return tile ? (*tile)[PlaceInTile(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))] : 0.0;
}

AttentionTexture& AttentionTexture::operator+=(const AttentionTexture& o) {
  REGARD_CHECK(o.resolution_ == resolution_);
  for (std::size_t i = 0; i < tiles_.size(); ++i) {
    if (!o.tiles_[i]) continue;
    if (!tiles_[i]) {
      tiles_[i] = NewTile(), *tiles_[i] = *o.tiles_[i];
      continue;
    }
    for (std::size_t k = 0; k < tiles_[i]->size(); ++k) (*tiles_[i])[k] += (*o.tiles_[i])[k];
  }
  return *this;
}

AttentionTexture& AttentionTexture::operator+=(AttentionTexture&& o) {
  if (&o == this) return *this += static_cast<const AttentionTexture&>(o);  // doubles every value
  REGARD_CHECK(o.resolution_ == resolution_);
  for (std::size_t i = 0; i < tiles_.size(); ++i)
    if (!tiles_[i]) tiles_[i] = std::move(o.tiles_[i]);
  *this += static_cast<const AttentionTexture&>(o);  // the tiles both hold
  for (TilePtr& t : o.tiles_) t.reset();
  return *this;
}

double AttentionTexture::Sum() const {
  double s = 0;
  for (const auto& t : tiles_)
    if (t)
      for (double v : *t) s += v;
  return s;
}

double AttentionTexture::Max() const {
  double m = 0;
  for (const auto& t : tiles_)
    if (t) m = std::max(m, *std::max_element(t->begin(), t->end()));
  return m;
}

std::size_t AttentionTexture::tiles_allocated() const {
  return static_cast<std::size_t>(
      std::count_if(tiles_.begin(), tiles_.end(), [](const auto& t) { return t != nullptr; }));
}

std::size_t AttentionTexture::bytes() const { return tiles_allocated() * sizeof(Tile); }

std::vector<float> AttentionTexture::ToFloat() const {
  std::vector<float> out(static_cast<std::size_t>(resolution_) * resolution_, 0.0f);
  for (int y = 0; y < resolution_; ++y)
    for (int x = 0; x < resolution_; ++x)
      out[static_cast<std::size_t>(y) * resolution_ + x] = static_cast<float>(At(x, y));
  return out;
}

}  // namespace regard::heatmap
