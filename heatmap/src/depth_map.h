// One eye's depth map for the cpu baker's shadow-map visibility (internal to heatmap/).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "regard/core/geometry.h"
#include "regard/scene/raycast.h"

namespace regard::heatmap::internal {

// One eye's depth map over the cone from the eye around the kernel's support (sphere of `reach`
// about p): distances along each pixel's centre ray, cast with Embree's coherent 16-ray packets.
// With stride S > 1, rays are cast first on every S-th pixel of each axis (the lattice); a cell of
// S × S pixels whose corners agree is filled in bilinearly: all see nothing within range (empty);
// those that meet something lie within S · 3 pixel footprints of each other, as one surface slanted
// up to 70° does (smooth); or, where some corners see nothing, the others meet one such surface
// within the support's depth range (open: its silhouette against what lies beyond the support,
// the open corners counting at the far plane). The other cells (mixed: two surfaces, one steeper,
// or an occluder's silhouette in front of the support, where texels could show between its
// corners) are cast pixel by pixel. Depth edges between surfaces within range are thus found at
// full resolution; an occluder that fits between the corners of a cell that is not mixed (thinner
// than S pixels) is missed. Filling in open cells rather than casting them halves the rays on the
// benchmark's shelf and moves the error against exact rays by a few hundredths of a percentage
// point (docs/accuracy.md).
//
// The map is made on demand: a pixel is worked out when the bake first reads it (At), the lattice
// in groups of 4 × 4 points (one packet), a cell when one of its pixels is read. Every pixel read
// has the value the whole map cast at once would give it (a pixel on an edge between two cells is
// cast when either cell is mixed, interpolated when neither is), but only the part of the cone
// where targets lie, and for the second eye only where the first does not see, costs rays.
struct DepthMap {
  Vec3d eye{0.0}, right{0.0}, up{0.0}, axis{0.0};
  double tan_half = 0;
  int n = 0;
  std::size_t rays = 0;

  // False where the eye lies (nearly) inside the support: no cone holds it. Casts nothing yet.
  bool Build(const scene::RayCaster& c, const Vec3d& e, const Vec3d& p, double reach, int res, int stride) {
    const double D = glm::distance(e, p);
    if (!(reach < 0.95 * D)) return false;
    caster_ = &c;
    eye = e, n = res;
    axis = (p - e) / D;
    const double sin_half = reach / D;
    tan_half = sin_half / std::sqrt(1 - sin_half * sin_half);
    const Vec3d helper = std::abs(axis.y) < 0.9 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0);
    right = glm::normalize(glm::cross(axis, helper));
    up = glm::cross(right, axis);
    far_ = D + reach + 1e-3;
    support_near_ = D - reach;
    footprint_ = 2 * tan_half / n;
    const int S = std::max(1, std::min(stride, n - 1));
    if (S != stride_ || n != static_cast<int>(interval_.size())) {
      stride_ = S;
      // The lattice: pixels 0, S, 2S, ... and the last one on each axis.
      at_.clear();
      for (int k = 0; k < n - 1; k += S) at_.push_back(k);
      at_.push_back(n - 1);
      interval_.resize(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i)
        interval_[static_cast<std::size_t>(i)] = std::min(i / S, static_cast<int>(at_.size()) - 2);
      frac_.assign((at_.size() - 1) * static_cast<std::size_t>(S + 1), 0.0f);
      for (std::size_t a = 0; a + 1 < at_.size(); ++a)
        for (int k = 0; k <= at_[a + 1] - at_[a]; ++k)
          frac_[a * static_cast<std::size_t>(S + 1) + static_cast<std::size_t>(k)] =
              static_cast<float>(k) / static_cast<float>(at_[a + 1] - at_[a]);
    }
    const std::size_t L = at_.size(), groups = (L + 3) / 4;
    depth_.assign(static_cast<std::size_t>(n) * n, kUnknownDepth);
    cell_.assign((L - 1) * (L - 1), kUnknown);
    group_cast_.assign(groups * groups, 0);
    return true;
  }

  // The depth (metres from the eye) at pixel (i, j), and at pixel p = j · n + i.
  __attribute__((always_inline)) float At(int i, int j) {
    return AtPixel(static_cast<std::int32_t>(Px(i, j)));
  }
  __attribute__((always_inline)) float AtPixel(std::int32_t p) {
    const float d = depth_[static_cast<std::size_t>(p)];
    if (__builtin_expect(Known(d), 1)) return d;
    Resolve(p % n, p / n);
    return depth_[static_cast<std::size_t>(p)];
  }
  // The depths as worked out so far (row-major, n a row): NaN where a pixel is not known yet.
  const float* depths() const { return depth_.data(); }
  static bool Known(float depth) { return depth == depth; }  // not NaN

 private:
  enum : std::uint8_t { kUnknown, kEmpty, kSmooth, kOpen, kMixed };

  std::size_t Px(int i, int j) const { return static_cast<std::size_t>(j) * n + i; }
  Vec3f Dir(int i, int j) const {
    const double a = (2.0 * (i + 0.5) / n - 1) * tan_half, b = (2.0 * (j + 0.5) / n - 1) * tan_half;
    return Vec3f(glm::normalize(axis + a * right + b * up));
  }
  // Casts the rays of `pixels_` into the map.
  void Cast() {
    dirs_.resize(pixels_.size());
    cast_.resize(pixels_.size());
    for (std::size_t k = 0; k < pixels_.size(); ++k)
      dirs_[k] = Dir(static_cast<int>(pixels_[k] % static_cast<std::uint32_t>(n)),
                     static_cast<int>(pixels_[k] / static_cast<std::uint32_t>(n)));
    caster_->Distances(eye, dirs_.data(), dirs_.size(), far_, cast_.data());
    const auto ffar = static_cast<float>(far_);
    for (std::size_t k = 0; k < pixels_.size(); ++k)
      depth_[pixels_[k]] = cast_[k] <= ffar ? cast_[k] : ffar;  // never NaN, which marks the unknown
    rays += pixels_.size();
    pixels_.clear();
  }
  // Lattice point (a, b) cast, with the rest of its group of 4 × 4.
  void EnsureLattice(std::size_t a, std::size_t b) {
    const std::size_t L = at_.size(), groups = (L + 3) / 4, g = b / 4 * groups + a / 4;
    if (group_cast_[g]) return;
    group_cast_[g] = 1;
    for (std::size_t y = b / 4 * 4; y < std::min(L, b / 4 * 4 + 4); ++y)
      for (std::size_t x = a / 4 * 4; x < std::min(L, a / 4 * 4 + 4); ++x)
        pixels_.push_back(static_cast<std::uint32_t>(Px(at_[x], at_[y])));
    Cast();
  }
  // Cell (a, b) (lattice points a … a + 1 by b … b + 1): its class, with its corners cast; a
  // cell that is not mixed has its inner pixels filled in, and those of its sides that no mixed
  // cell shares (a side shared with a cell not classified yet is filled in with that cell, or
  // when read); a mixed one has all of its pixels cast.
  std::uint8_t Classify(std::size_t a, std::size_t b) {
    std::uint8_t& c = cell_[b * (at_.size() - 1) + a];
    if (c != kUnknown) return c;
    for (std::size_t y = b; y <= b + 1; ++y)
      for (std::size_t x = a; x <= a + 1; ++x) EnsureLattice(x, y);
    const int i0 = at_[a], i1 = at_[a + 1], j0 = at_[b], j1 = at_[b + 1];
    const float d[4] = {depth_[Px(i0, j0)], depth_[Px(i1, j0)], depth_[Px(i0, j1)], depth_[Px(i1, j1)]};
    // The corners that meet something within range, and how far apart they lie.
    const auto ffar = static_cast<float>(far_);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    int open = 0;
    for (const float v : d) {
      if (v >= ffar) {
        ++open;
        continue;
      }
      lo = std::min(lo, v), hi = std::max(hi, v);
    }
    const bool surface = open < 4 && hi - lo <= static_cast<float>(3 * stride_ * footprint_ * lo);
    // An open cell's surface must lie within the support's depth range: the silhouette of an
    // occluder in front of it could hide texels between the corners.
    const bool open_ok = open == 0 || lo >= static_cast<float>(support_near_);
    c = open == 4 ? kEmpty : !surface || !open_ok ? kMixed : open ? kOpen : kSmooth;
    if (c == kMixed) {
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i)
          if (!Known(depth_[Px(i, j)])) pixels_.push_back(static_cast<std::uint32_t>(Px(i, j)));
      if (!pixels_.empty()) Cast();
      return c;
    }
    // Each side (left, right, lower, upper) can be filled in now where the cell across it is
    // classified and not mixed, or there is none (the map's border).
    const std::size_t cells = at_.size() - 1;
    auto settled = [&](bool border, std::size_t na, std::size_t nb) {
      if (border) return true;
      const std::uint8_t o = cell_[nb * cells + na];
      return o != kUnknown && o != kMixed;
    };
    const bool side[4] = {settled(a == 0, a - 1, b), settled(a + 1 == cells, a + 1, b),
                          settled(b == 0, a, b - 1), settled(b + 1 == cells, a, b + 1)};
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const std::size_t p = Px(i, j);
        if (Known(depth_[p])) continue;  // the corners, and sides filled in or cast before
        if ((i == i0 || i == i1 || j == j0 || j == j1) && !side[i == i0 ? 0 : i == i1 ? 1 : j == j0 ? 2 : 3])
          continue;
        depth_[p] = Interpolate(i, j, a, b);
      }
    return c;
  }
  // Pixel (i, j) filled in from the corners of cell (a, b), which is not mixed: `far` in an empty
  // cell, else bilinear between the corners (in an open cell, those that meet nothing count at
  // `far`).
  float Interpolate(int i, int j, std::size_t a, std::size_t b) const {
    if (cell_[b * (at_.size() - 1) + a] == kEmpty) return static_cast<float>(far_);
    const int i0 = at_[a], i1 = at_[a + 1], j0 = at_[b], j1 = at_[b + 1];
    const float d00 = depth_[Px(i0, j0)], d10 = depth_[Px(i1, j0)], d01 = depth_[Px(i0, j1)],
                d11 = depth_[Px(i1, j1)];
    const auto row = static_cast<std::size_t>(stride_ + 1);
    const float u = frac_[a * row + static_cast<std::size_t>(i - i0)],
                v = frac_[b * row + static_cast<std::size_t>(j - j0)];
    return (1 - v) * ((1 - u) * d00 + u * d10) + v * ((1 - u) * d01 + u * d11);
  }
  // Pixel (i, j) worked out: a lattice point is cast; a pixel of a mixed cell is cast with the rest
  // of that cell; a pixel only of cells that are not mixed is filled in.
  __attribute__((noinline)) void Resolve(int i, int j) {
    // The lattice intervals holding a coordinate (two where it lies on an inner lattice line), and
    // its lattice index where it lies on one (else −1). Only the last pixel lies on the upper end
    // of its interval; every other lattice coordinate starts one.
    auto intervals = [&](int x, std::size_t out[2], int* on) {
      const auto a = static_cast<std::size_t>(interval_[static_cast<std::size_t>(x)]);
      int count = 0;
      *on = x == at_[a] ? static_cast<int>(a) : x == at_[a + 1] ? static_cast<int>(a + 1) : -1;
      if (x == at_[a] && a > 0) out[count++] = a - 1;
      out[count++] = a;
      return count;
    };
    std::size_t ai[2], bi[2];
    int on_i = -1, on_j = -1;
    const int na = intervals(i, ai, &on_i), nb = intervals(j, bi, &on_j);
    if (on_i >= 0 && on_j >= 0)
      return EnsureLattice(static_cast<std::size_t>(on_i), static_cast<std::size_t>(on_j));
    bool mixed = false;
    for (int y = 0; y < nb; ++y)
      for (int x = 0; x < na; ++x) mixed = Classify(ai[x], bi[y]) == kMixed || mixed;
    if (mixed) return;  // cast with its mixed cell
    depth_[Px(i, j)] = Interpolate(i, j, ai[0], bi[0]);
  }

  const scene::RayCaster* caster_ = nullptr;
  double far_ = 0, support_near_ = 0, footprint_ = 0;
  int stride_ = 0;
  static constexpr float kUnknownDepth = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> depth_;              // NaN: not worked out yet
  std::vector<int> at_;                   // the lattice's pixel coordinates (both axes)
  std::vector<int> interval_;             // per pixel coordinate: a with at[a] ≤ x ≤ at[a + 1]
  std::vector<float> frac_;               // (x − at[a]) / (at[a + 1] − at[a]), stride + 1 per interval a
  std::vector<std::uint8_t> cell_;        // per cell of the lattice, row-major
  std::vector<std::uint8_t> group_cast_;  // per group of 4 × 4 lattice points
  std::vector<std::uint32_t> pixels_;     // scratch: pixels to cast
  std::vector<Vec3f> dirs_;
  std::vector<float> cast_;
};

}  // namespace regard::heatmap::internal
