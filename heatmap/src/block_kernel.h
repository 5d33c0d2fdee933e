// The baker's innermost loop over one full 8 × 8 block of texels (64 points in a row of the texel
// surface, whose values are 64 consecutive doubles of a tile): the 3D Gaussian's weight at each
// point, and the weighted add into the tile; and the arithmetic of the per-texel shadow-map test.
// Built for AVX-512 (16 floats a step), AVX2 + FMA (8) and plain x86-64 (the same arithmetic one
// value at a time), and chosen once by what the processor has.
#pragma once

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace regard::heatmap::internal {

inline constexpr int kBlockTexels = 64;

// The set bits of a block's mask, inline (the builtin is a call into libgcc on plain x86-64).
inline int Popcount(std::uint64_t m) {
  m -= (m >> 1) & 0x5555555555555555ull;
  m = (m & 0x3333333333333333ull) + ((m >> 2) & 0x3333333333333333ull);
  m = (m + (m >> 4)) & 0x0F0F0F0F0F0F0F0Full;
  return static_cast<int>((m * 0x0101010101010101ull) >> 56);
}

// The event's Gaussian in a node's frame: for a local difference Δ = x − p,
//   r² = Δᵀ G Δ − coef · (h · Δ)²,   weight = e^(−r² · inv2s2)   where r² ≤ cut2, else 0,
// with G = linᵀ lin (the node's scale), h the line of sight in the node's frame and coef the share
// of the depth uncertainty (0 for the isotropic kernel). gxy, gxz, gyz are already doubled.
// `round`: G = gxx · I and coef = 0 (a node scaled evenly, the isotropic kernel), so that
// r² = gxx |Δ|², worked out with 4 of the general form's 11 multiplies.
struct Gaussian {
  float px, py, pz;
  float gxx, gyy, gzz, gxy, gxz, gyz;
  float hx, hy, hz, coef;
  float cut2, inv2s2;
  bool round = false;
};

// The builds; BestIsa() is the fastest this processor runs (checked once), SupportedIsas() all it runs.
enum class Isa : std::uint8_t { kPortable, kAvx2, kAvx512 };
Isa BestIsa();
std::vector<Isa> SupportedIsas();
const char* ToString(Isa isa);

// r² at a local difference (dx, dy, dz), on one value (F = float) or several (a vector of floats).
template <class F>
__attribute__((always_inline)) inline F Radius2(const Gaussian& g, F dx, F dy, F dz) {
  const F along = g.hx * dx + g.hy * dy + g.hz * dz;
  return g.gxx * dx * dx + g.gyy * dy * dy + g.gzz * dz * dz + g.gxy * dx * dy + g.gxz * dx * dz +
         g.gyz * dy * dz - g.coef * along * along;
}

inline constexpr float kLog2e = 1.44269504088896341f;
inline constexpr float kLn2Hi = 0.693359375f, kLn2Lo = -2.12194440e-4f;  // ln 2 in two parts
inline constexpr float kMaxT = 80.0f;

// e^r for |r| ≤ ln 2 / 2 (Cephes' single-precision polynomial), on one value (F = float) or
// several (a vector of floats). The polynomial in pairs of terms (Estrin's scheme): r² and the
// three pairs side by side, then the steps that join them, five deep instead of Horner's eight.
template <class F>
__attribute__((always_inline)) inline F ExpSmall(F r) {
  const F r2 = r * r;
  const F hi = r * 1.9875691500e-4f + 1.3981999507e-3f;
  const F mid = r * 8.3334519073e-3f + 4.1665795894e-2f;
  const F lo = r * 1.6666665459e-1f + 5.0000001201e-1f;
  const F p = (hi * r2 + mid) * r2 + lo;
  return p * r2 + r + 1.0f;
}

// e^(−t) for 0 ≤ t ≤ 80 (larger t is taken as 80): e^r times the power of two 2ⁿ written into the
// exponent bits, −t = n ln 2 + r; within 2e-7 relative.
inline float ExpNeg(float t) {
  const float x = -std::min(t, kMaxT);
  const float n = std::floor(x * kLog2e + 0.5f);
  const float e = ExpSmall(x - n * kLn2Hi - n * kLn2Lo);
  const std::int32_t bits = (static_cast<std::int32_t>(n) + 127) * (1 << 23);
  float scale;
  std::memcpy(&scale, &bits, sizeof scale);
  return e * scale;
}

// The weights of the 64 points x, y, z (mesh frame) into w (0 beyond the cut, and at NaN points);
// returns the mask of those within the cut (bit i: point i).
std::uint64_t GaussianWeights(const float* x, const float* y, const float* z, const Gaussian& g, float* w,
                              Isa isa = BestIsa());

// out[i] += scale · w[i] for i < 64.
void AddScaled(const float* w, double scale, double* out, Isa isa = BestIsa());

// One eye's depth map as a node's frame sees it, for the per-texel shadow-map test.
struct ShadowEye {
  float b[9], c[3];  // the map frame from the node's frame: q = B x + c (B row-major)
  float e[3];        // the eye, node frame
  float to_px;       // pixels per unit of q.x / q.z: n / (2 tan(half angle))
  float half_n;      // n / 2
  float footprint;   // a pixel's width per metre of distance: 2 tan(half angle) / n
  float flip;        // −1 for a mirroring node (its winding turns round), else 1
  float scale;       // the node's scale (cube root of |det|): local facing to metres
  std::int32_t n;    // pixels per side
};

// The shadow-map test of the 64 points of a block's run (node frame, unit normals nx, ny, nz),
// split into what needs the map and what does not. For each point: the pixel its direction from
// the eye falls in (j · n + i, clamped to the map), or −1 where the point faces away from the eye
// or lies behind it; its distance r from the eye; and the bias, which grows with the pixel's
// footprint at r and the surface's slant there: footprint · r · (0.5 + (1 − cos²)/cos), cos =
// facing · scale / r ≥ 0.03. The point is seen where r ≤ depth(pixel) + bias.
void ShadowLookups(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                   const float* nz, const ShadowEye& m, std::int32_t* pixel, float* r, float* bias,
                   Isa isa = BestIsa());

// The pixels a whole-block test reads: those of rows j0 … j1 and columns i0 … i1 (at most 17) of
// a depth map `n` pixels a row whose centres lie within the disc about (u, v) of squared radius
// disc2, (i + 0.5 − u)² ≤ disc2 − (j + 0.5 − v)². Returns how many there are, and writes to `out`
// (row-major, at most 17 × 17) those whose depth is below `limit` or not known yet (NaN): the ones
// the test must look at one by one; `*listed` is their number.
int DiscPixels(const float* depth, int n, int i0, int i1, int j0, int j1, float u, float v, float disc2,
               float limit, std::int32_t* out, int* listed, Isa isa = BestIsa());

// How far point (x, y, z) with unit normal (nx, ny, nz) faces the eye (node frame, before the
// node's scale): > 0 where it faces it. On one value (F = float) or several (a vector of floats).
template <class F>
__attribute__((always_inline)) inline F FacingEye(const ShadowEye& m, F x, F y, F z, F nx, F ny, F nz) {
  return m.flip * (nx * (m.e[0] - x) + ny * (m.e[1] - y) + nz * (m.e[2] - z));
}

// A point's place in the eye's map frame, q = B x + c; on one value or several.
template <class F>
struct MapFramePoint {
  F x, y, z;
};
template <class F>
__attribute__((always_inline)) inline MapFramePoint<F> InMapFrame(const ShadowEye& m, F x, F y, F z) {
  return {m.b[0] * x + m.b[1] * y + m.b[2] * z + m.c[0], m.b[3] * x + m.b[4] * y + m.b[5] * z + m.c[1],
          m.b[6] * x + m.b[7] * y + m.b[8] * z + m.c[2]};
}

// The shadow test's bias (ShadowLookups) for a point at squared distance d2 = r² from the eye that
// faces it by `facing` (FacingEye); on one value or several.
template <class F>
__attribute__((always_inline)) inline F ShadowBias(const ShadowEye& m, F facing, F d2, F r) {
  const F fa = facing * m.scale, floor_a = 0.03f * r;
  const F a = fa > floor_a ? fa : floor_a;
  const F slant = (d2 - a * a) / (a * r);
  return r * (1e-4f + m.footprint * (0.5f + slant));
}

// The mask of the 64 points of a block's run (node frame, unit normals) that face the eye (FacingEye
// > 0; bit i: point i; NaN slots do not).
std::uint64_t FacingMask(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                         const float* nz, const ShadowEye& m, Isa isa = BestIsa());

// The shadow test of one point (ShadowLookups' arithmetic, which its AVX2 build repeats eight
// points a step): returns the pixel (−1: facing away, or behind the eye) and writes r and the bias.
inline std::int32_t ShadowPoint(const ShadowEye& m, float x, float y, float z, float nx, float ny, float nz,
                                float* r, float* bias) {
  const float facing = FacingEye(m, x, y, z, nx, ny, nz);
  const auto [qx, qy, qz] = InMapFrame(m, x, y, z);
  const float to_px = m.to_px / std::max(qz, 1e-30f);
  // Toward zero, as cvttps2dq (out of range or NaN: the least int, clamped to 0).
  auto to_int = [](float v) {
    return v > -2147483648.0f && v < 2147483648.0f ? static_cast<std::int32_t>(v) : INT32_MIN;
  };
  const std::int32_t pi = std::clamp(to_int(qx * to_px + m.half_n), 0, m.n - 1);
  const std::int32_t pj = std::clamp(to_int(qy * to_px + m.half_n), 0, m.n - 1);
  const float d2 = qx * qx + qy * qy + qz * qz;
  *r = std::sqrt(d2);
  *bias = ShadowBias(m, facing, d2, *r);
  return facing > 0 && qz > 0 ? pj * m.n + pi : -1;
}

}  // namespace regard::heatmap::internal
