#include "regard/heatmap/texture.h"

#include <algorithm>

#include "regard/core/status.h"

namespace regard::heatmap {

AttentionTexture::AttentionTexture(int resolution)
    : resolution_(resolution), tiles_per_side_((resolution + kTile - 1) / kTile) {
  REGARD_CHECK(resolution > 0);
  tiles_.resize(static_cast<std::size_t>(tiles_per_side_) * tiles_per_side_);
}

AttentionTexture::AttentionTexture(const AttentionTexture& o)
    : resolution_(o.resolution_), tiles_per_side_(o.tiles_per_side_) {
  tiles_.resize(o.tiles_.size());
  for (std::size_t i = 0; i < tiles_.size(); ++i)
    if (o.tiles_[i]) tiles_[i] = std::make_unique<Tile>(*o.tiles_[i]);
}

AttentionTexture& AttentionTexture::operator=(const AttentionTexture& o) {
  if (this != &o) *this = AttentionTexture(o);
  return *this;
}

std::unique_ptr<AttentionTexture::Tile> AttentionTexture::NewTile() {
  auto tile = std::make_unique<Tile>();
  tile->fill(0.0);
  return tile;
}

double AttentionTexture::At(int x, int y) const {
  const std::unique_ptr<Tile>& tile = tiles_[TileOf(x, y)];
  return tile ? (*tile)[PlaceInTile(static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y))] : 0.0;
}

AttentionTexture& AttentionTexture::operator+=(const AttentionTexture& o) {
  REGARD_CHECK(o.resolution_ == resolution_);
  for (std::size_t i = 0; i < tiles_.size(); ++i) {
    if (!o.tiles_[i]) continue;
    if (!tiles_[i]) {
      tiles_[i] = std::make_unique<Tile>(*o.tiles_[i]);
      continue;
    }
    for (std::size_t k = 0; k < tiles_[i]->size(); ++k) (*tiles_[i])[k] += (*o.tiles_[i])[k];
  }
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
