// The shared templates are always inlined, so no vector ever crosses a call: the warning about
// the ABI of 32-byte vectors in builds without AVX does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"

#include "block_kernel.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace regard::heatmap::internal {
namespace {

std::uint64_t WeightsPortable(const float* x, const float* y, const float* z, const Gaussian& g, float* w) {
  std::uint64_t in = 0;
  for (int i = 0; i < kBlockTexels; ++i) {
    const float dx = x[i] - g.px, dy = y[i] - g.py, dz = z[i] - g.pz;
    const float r2 = g.round ? g.gxx * (dx * dx + dy * dy + dz * dz) : Radius2(g, dx, dy, dz);
    const bool inside = r2 <= g.cut2;
    w[i] = inside ? ExpNeg(r2 * g.inv2s2) : 0.0f;
    in |= std::uint64_t{inside} << i;
  }
  return in;
}

void AddScaledPortable(const float* w, double scale, double* out) {
  for (int i = 0; i < kBlockTexels; ++i) out[i] += scale * static_cast<double>(w[i]);
}

void ShadowLookupsPortable(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                           const float* nz, const ShadowEye& m, std::int32_t* pixel, float* r, float* bias) {
  for (int i = 0; i < kBlockTexels; ++i)
    pixel[i] = ShadowPoint(m, x[i], y[i], z[i], nx[i], ny[i], nz[i], &r[i], &bias[i]);
}

int DiscPixelsPortable(const float* depth, int n, int i0, int i1, int j0, int j1, float u, float v,
                       float disc2, float limit, std::int32_t* out, int* listed) {
  int count = 0, bad = 0;
  for (int j = j0; j <= j1; ++j) {
    const float dv = static_cast<float>(j) + 0.5f - v, room = disc2 - dv * dv;
    for (int i = i0; i <= i1; ++i) {
      const float du = static_cast<float>(i) + 0.5f - u;
      const bool in = du * du <= room;
      const std::int32_t p = j * n + i;
      out[bad] = p;
      count += in;
      bad += in && !(depth[p] >= limit);
    }
  }
  *listed = bad;
  return count;
}

std::uint64_t FacingMaskPortable(const float* x, const float* y, const float* z, const float* nx,
                                 const float* ny, const float* nz, const ShadowEye& m) {
  std::uint64_t mask = 0;
  for (int i = 0; i < kBlockTexels; ++i)
    mask |= std::uint64_t{FacingEye(m, x[i], y[i], z[i], nx[i], ny[i], nz[i]) > 0} << i;
  return mask;
}

#if defined(__x86_64__)
using V8f = float __attribute__((vector_size(32)));
using V8i = std::int32_t __attribute__((vector_size(32)));
using V4d = double __attribute__((vector_size(32)));

__attribute__((target("avx2,fma"), always_inline)) inline V8f Load8(const float* p) {
  V8f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// ExpNeg on a vector of floats VF (VI: the same number of int32), with n the nearest integer to
// x log₂e (ties to even, where the scalar version rounds them up: either keeps |r| ≤ ln 2 / 2):
// added to 1.5 · 2²³, a float of magnitude below 2²² lands on an integer, which its low mantissa
// bits then hold.
template <class VF, class VI>
__attribute__((always_inline)) inline VF ExpNegV(VF t) {
  constexpr float kRound = 12582912.0f;  // 1.5 · 2²³
  const VF x = -(t < kMaxT ? t : kMaxT);
  const VF y = x * kLog2e + kRound;
  const VI n = reinterpret_cast<VI>(y) - 0x4B400000;  // the bits of kRound
  const VF nf = y - kRound;
  const VF e = ExpSmall(x - nf * kLn2Hi - nf * kLn2Lo);
  return e * reinterpret_cast<VF>((n + 127) << 23);
}

// The weights of 64 points, W = sizeof(VF) / 4 a step; `kRound`: g.round, decided outside the loop.
template <class VF, class VI, bool kRound>
__attribute__((always_inline)) inline void WeightsV(const float* x, const float* y, const float* z,
                                                    const Gaussian& g, float* w) {
  constexpr int W = sizeof(VF) / sizeof(float);
  auto load = [](const float* p) __attribute__((always_inline)) {
    VF v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  for (int i = 0; i < kBlockTexels; i += W) {
    const VF dx = load(x + i) - g.px, dy = load(y + i) - g.py, dz = load(z + i) - g.pz;
    VF r2;
    if constexpr (kRound)
      r2 = g.gxx * (dx * dx + dy * dy + dz * dz);
    else
      r2 = Radius2(g, dx, dy, dz);
    const VI inside = r2 <= g.cut2;  // −1 or 0
    const VF v = inside ? ExpNegV<VF, VI>(r2 * g.inv2s2) : VF{};
    std::memcpy(w + i, &v, sizeof v);
  }
}

// The mask of the nonzero values among 64 (the weights within the cut: e^(−t) for t ≤ 80 is
// a normal float).
__attribute__((target("avx2,fma"))) std::uint64_t NonzeroAvx2(const float* w) {
  std::uint64_t m = 0;
  for (int i = 0; i < kBlockTexels; i += 8)
    m |= static_cast<std::uint64_t>(static_cast<unsigned>(
             _mm256_movemask_ps(_mm256_cmp_ps(_mm256_loadu_ps(w + i), _mm256_setzero_ps(), _CMP_NEQ_OQ))))
         << i;
  return m;
}

__attribute__((target("avx2,fma"))) std::uint64_t WeightsAvx2(const float* x, const float* y, const float* z,
                                                              const Gaussian& g, float* w) {
  if (g.round)
    WeightsV<V8f, V8i, true>(x, y, z, g, w);
  else
    WeightsV<V8f, V8i, false>(x, y, z, g, w);
  return NonzeroAvx2(w);
}

using V16f = float __attribute__((vector_size(64)));
using V16i = std::int32_t __attribute__((vector_size(64)));
using V8d = double __attribute__((vector_size(64)));

// WeightsV sixteen points a step with AVX-512's own instructions for the exponential's two ends:
// n rounded to the nearest integer by vrndscaleps and e^r scaled by 2ⁿ with vscalefps (instead of
// the bit arithmetic of ExpNegV), the zeros beyond the cut by the compare's mask, which is also
// the mask returned. (The rounding through its masked form: GCC 12 warns about the plain one's
// undefined source.)
template <bool kRound>
__attribute__((target("avx512f,fma"), always_inline)) inline std::uint64_t WeightsAvx512Loop(
    const float* x, const float* y, const float* z, const Gaussian& g, float* w) {
  std::uint64_t mask = 0;
  for (int i = 0; i < kBlockTexels; i += 16) {
    V16f px, py, pz;
    std::memcpy(&px, x + i, sizeof px);
    std::memcpy(&py, y + i, sizeof py);
    std::memcpy(&pz, z + i, sizeof pz);
    const V16f dx = px - g.px, dy = py - g.py, dz = pz - g.pz;
    V16f r2;
    if constexpr (kRound)
      r2 = g.gxx * (dx * dx + dy * dy + dz * dz);
    else
      r2 = Radius2(g, dx, dy, dz);
    const __mmask16 inside =
        _mm512_cmp_ps_mask(reinterpret_cast<__m512>(r2), _mm512_set1_ps(g.cut2), _CMP_LE_OQ);
    const V16f t = r2 * g.inv2s2;
    const V16f xe = -(t < kMaxT ? t : kMaxT);
    const __m512 n = _mm512_maskz_roundscale_ps(0xFFFF, reinterpret_cast<__m512>(xe * kLog2e),
                                                _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
    const V16f nf = reinterpret_cast<V16f>(n);
    const V16f e = ExpSmall(xe - nf * kLn2Hi - nf * kLn2Lo);
    _mm512_storeu_ps(w + i, _mm512_maskz_scalef_ps(inside, reinterpret_cast<__m512>(e), n));
    mask |= std::uint64_t{inside} << i;
  }
  return mask;
}

__attribute__((target("avx512f,fma"))) std::uint64_t WeightsAvx512(const float* x, const float* y,
                                                                   const float* z, const Gaussian& g,
                                                                   float* w) {
  return g.round ? WeightsAvx512Loop<true>(x, y, z, g, w) : WeightsAvx512Loop<false>(x, y, z, g, w);
}

// Toward zero (out of range or NaN: the least int), then clamped to [0, hi]. (AVX-512's
// instructions here and below through their masked forms: GCC 12 warns about the plain ones'
// undefined sources.)
__attribute__((target("avx512f"), always_inline)) inline __m512i ClampedPixel16(V16f v, __m512i hi) {
  const __m512i k = _mm512_maskz_cvttps_epi32(0xFFFF, reinterpret_cast<__m512>(v));
  return _mm512_maskz_min_epi32(0xFFFF, _mm512_maskz_max_epi32(0xFFFF, k, _mm512_setzero_si512()), hi);
}

__attribute__((target("avx512f,fma"))) std::uint64_t FacingMaskAvx512(const float* x, const float* y,
                                                                      const float* z, const float* nx,
                                                                      const float* ny, const float* nz,
                                                                      const ShadowEye& m) {
  std::uint64_t mask = 0;
  for (int i = 0; i < kBlockTexels; i += 16) {
    V16f px, py, pz, qx, qy, qz;
    std::memcpy(&px, x + i, sizeof px), std::memcpy(&py, y + i, sizeof py),
        std::memcpy(&pz, z + i, sizeof pz);
    std::memcpy(&qx, nx + i, sizeof qx), std::memcpy(&qy, ny + i, sizeof qy),
        std::memcpy(&qz, nz + i, sizeof qz);
    const V16f facing = FacingEye(m, px, py, pz, qx, qy, qz);
    mask |=
        std::uint64_t{_mm512_cmp_ps_mask(reinterpret_cast<__m512>(facing), _mm512_setzero_ps(), _CMP_GT_OQ)}
        << i;
  }
  return mask;
}

// ShadowPoint, sixteen points a step (ShadowLookupsAvx2's arithmetic).
__attribute__((target("avx512f,fma"))) void ShadowLookupsAvx512(const float* x, const float* y,
                                                                const float* z, const float* nx,
                                                                const float* ny, const float* nz,
                                                                const ShadowEye& m, std::int32_t* pixel,
                                                                float* r, float* bias) {
  auto load = [](const float* p) __attribute__((always_inline)) {
    V16f v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  const __m512i hi = _mm512_set1_epi32(m.n - 1);
  for (int i = 0; i < kBlockTexels; i += 16) {
    const V16f px = load(x + i), py = load(y + i), pz = load(z + i);
    const V16f facing = FacingEye(m, px, py, pz, load(nx + i), load(ny + i), load(nz + i));
    const auto [qx, qy, qz] = InMapFrame(m, px, py, pz);
    const V16f to_px = m.to_px / (qz > 1e-30f ? qz : V16f{} + 1e-30f);
    const __m512i pi = ClampedPixel16(qx * to_px + m.half_n, hi),
                  pj = ClampedPixel16(qy * to_px + m.half_n, hi);
    const V16f d2 = qx * qx + qy * qy + qz * qz;
    const auto ri = reinterpret_cast<V16f>(_mm512_maskz_sqrt_ps(0xFFFF, reinterpret_cast<__m512>(d2)));
    const V16f bi = ShadowBias(m, facing, d2, ri);
    const __mmask16 front =
        _mm512_cmp_ps_mask(reinterpret_cast<__m512>(facing), _mm512_setzero_ps(), _CMP_GT_OQ) &
        _mm512_cmp_ps_mask(reinterpret_cast<__m512>(qz), _mm512_setzero_ps(), _CMP_GT_OQ);
    const __m512i p = _mm512_mask_add_epi32(_mm512_set1_epi32(-1), front,
                                            _mm512_mullo_epi32(pj, _mm512_set1_epi32(m.n)), pi);
    _mm512_storeu_si512(pixel + i, p);
    std::memcpy(r + i, &ri, sizeof ri);
    std::memcpy(bias + i, &bi, sizeof bi);
  }
}

__attribute__((target("avx512f,fma"))) void AddScaledAvx512(const float* w, double scale, double* out) {
  for (int i = 0; i < kBlockTexels; i += 16) {
    V16f v;
    std::memcpy(&v, w + i, sizeof v);
    V8d lo, hi;
    std::memcpy(&lo, out + i, sizeof lo);
    std::memcpy(&hi, out + i + 8, sizeof hi);
    lo += scale * __builtin_convertvector(__builtin_shufflevector(v, v, 0, 1, 2, 3, 4, 5, 6, 7), V8d);
    hi += scale * __builtin_convertvector(__builtin_shufflevector(v, v, 8, 9, 10, 11, 12, 13, 14, 15), V8d);
    std::memcpy(out + i, &lo, sizeof lo);
    std::memcpy(out + i + 8, &hi, sizeof hi);
  }
}

// Toward zero (out of range or NaN: the least int), then clamped to [0, hi].
__attribute__((target("avx2,fma"), always_inline)) inline V8i ClampedPixel(V8f v, std::int32_t hi) {
  const auto k = reinterpret_cast<V8i>(_mm256_cvttps_epi32(reinterpret_cast<__m256>(v)));
  const V8i lo = k < 0 ? V8i{} : k;
  return lo > hi ? V8i{} + hi : lo;
}

__attribute__((target("avx2,fma"))) void ShadowLookupsAvx2(const float* x, const float* y, const float* z,
                                                           const float* nx, const float* ny, const float* nz,
                                                           const ShadowEye& m, std::int32_t* pixel, float* r,
                                                           float* bias) {
  // ShadowPoint, eight points a step.
  for (int i = 0; i < kBlockTexels; i += 8) {
    const V8f px = Load8(x + i), py = Load8(y + i), pz = Load8(z + i);
    const V8f facing = FacingEye(m, px, py, pz, Load8(nx + i), Load8(ny + i), Load8(nz + i));
    const auto [qx, qy, qz] = InMapFrame(m, px, py, pz);
    const V8f to_px = m.to_px / (qz > 1e-30f ? qz : V8f{} + 1e-30f);
    const V8i pi = ClampedPixel(qx * to_px + m.half_n, m.n - 1),
              pj = ClampedPixel(qy * to_px + m.half_n, m.n - 1);
    const V8f d2 = qx * qx + qy * qy + qz * qz;
    const V8f ri = reinterpret_cast<V8f>(_mm256_sqrt_ps(reinterpret_cast<__m256>(d2)));
    const V8f bi = ShadowBias(m, facing, d2, ri);
    const V8i p = (facing > 0.0f) & (qz > 0.0f) ? pj * m.n + pi : V8i{} - 1;
    std::memcpy(pixel + i, &p, sizeof p);
    std::memcpy(r + i, &ri, sizeof ri);
    std::memcpy(bias + i, &bi, sizeof bi);
  }
}

// The DiscPixels builds do not fuse multiplies and adds (as the plain build cannot), so that every
// build decides the pixels at the disc's rim alike.
// DiscPixels eight columns a step: the disc's mask, its depths read under it, and the pixels below
// the limit (or NaN) written out one by one (there are few).
__attribute__((target("avx2,fma"), optimize("fp-contract=off"))) int DiscPixelsAvx2(
    const float* depth, int n, int i0, int i1, int j0, int j1, float u, float v, float disc2, float limit,
    std::int32_t* out, int* listed) {
  const __m256i iota = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256 half = _mm256_set1_ps(0.5f), uu = _mm256_set1_ps(u), lim = _mm256_set1_ps(limit);
  int count = 0, bad = 0;
  for (int j = j0; j <= j1; ++j) {
    const float dv = static_cast<float>(j) + 0.5f - v, room = disc2 - dv * dv;
    const __m256 rr = _mm256_set1_ps(room);
    for (int c = i0; c <= i1; c += 8) {
      const __m256i col = _mm256_add_epi32(_mm256_set1_epi32(c), iota);
      const __m256 du = _mm256_sub_ps(_mm256_add_ps(_mm256_cvtepi32_ps(col), half), uu);
      const __m256 in =
          _mm256_and_ps(_mm256_cmp_ps(_mm256_mul_ps(du, du), rr, _CMP_LE_OQ),
                        _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(i1 + 1), col)));
      const int in_bits = _mm256_movemask_ps(in);
      if (!in_bits) continue;
      count += __builtin_popcount(static_cast<unsigned>(in_bits));
      const __m256 d = _mm256_maskload_ps(depth + j * n + c, _mm256_castps_si256(in));
      for (auto b = static_cast<unsigned>(
               _mm256_movemask_ps(_mm256_and_ps(in, _mm256_cmp_ps(d, lim, _CMP_NGE_UQ))));
           b; b &= b - 1)
        out[bad++] = j * n + c + __builtin_ctz(b);
    }
  }
  *listed = bad;
  return count;
}

// DiscPixels sixteen columns a step, the pixels to look at compressed into `out`.
__attribute__((target("avx512f"), optimize("fp-contract=off"))) int DiscPixelsAvx512(
    const float* depth, int n, int i0, int i1, int j0, int j1, float u, float v, float disc2, float limit,
    std::int32_t* out, int* listed) {
  const __m512i iota = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  const __m512 half = _mm512_set1_ps(0.5f), uu = _mm512_set1_ps(u), lim = _mm512_set1_ps(limit);
  int count = 0, bad = 0;
  for (int j = j0; j <= j1; ++j) {
    const float dv = static_cast<float>(j) + 0.5f - v, room = disc2 - dv * dv;
    const __m512 rr = _mm512_set1_ps(room);
    for (int c = i0; c <= i1; c += 16) {
      const __m512i col = _mm512_add_epi32(_mm512_set1_epi32(c), iota);
      // (The conversion by vector cast: GCC 12 warns about _mm512_cvtepi32_ps's undefined source.)
      const auto colf = reinterpret_cast<__m512>(__builtin_convertvector(reinterpret_cast<V16i>(col), V16f));
      const __m512 du = _mm512_sub_ps(_mm512_add_ps(colf, half), uu);
      const __mmask16 in = _mm512_mask_cmp_ps_mask(_mm512_cmpgt_epi32_mask(_mm512_set1_epi32(i1 + 1), col),
                                                   _mm512_mul_ps(du, du), rr, _CMP_LE_OQ);
      if (!in) continue;
      count += __builtin_popcount(in);
      const __mmask16 low =
          _mm512_mask_cmp_ps_mask(in, _mm512_maskz_loadu_ps(in, depth + j * n + c), lim, _CMP_NGE_UQ);
      _mm512_mask_compressstoreu_epi32(out + bad, low, _mm512_add_epi32(_mm512_set1_epi32(j * n), col));
      bad += __builtin_popcount(low);
    }
  }
  *listed = bad;
  return count;
}

__attribute__((target("avx2,fma"))) std::uint64_t FacingMaskAvx2(const float* x, const float* y,
                                                                 const float* z, const float* nx,
                                                                 const float* ny, const float* nz,
                                                                 const ShadowEye& m) {
  std::uint64_t mask = 0;
  for (int i = 0; i < kBlockTexels; i += 8) {
    const V8f px = Load8(x + i), py = Load8(y + i), pz = Load8(z + i);
    const V8f facing = FacingEye(m, px, py, pz, Load8(nx + i), Load8(ny + i), Load8(nz + i));
    mask |= std::uint64_t{static_cast<unsigned>(_mm256_movemask_ps(
                _mm256_cmp_ps(reinterpret_cast<__m256>(facing), _mm256_setzero_ps(), _CMP_GT_OQ)))}
            << i;
  }
  return mask;
}

__attribute__((target("avx2,fma"))) void AddScaledAvx2(const float* w, double scale, double* out) {
  for (int i = 0; i < kBlockTexels; i += 8) {
    const V8f v = Load8(w + i);
    V4d lo, hi;
    std::memcpy(&lo, out + i, sizeof lo);
    std::memcpy(&hi, out + i + 4, sizeof hi);
    lo += scale * __builtin_convertvector(__builtin_shufflevector(v, v, 0, 1, 2, 3), V4d);
    hi += scale * __builtin_convertvector(__builtin_shufflevector(v, v, 4, 5, 6, 7), V4d);
    std::memcpy(out + i, &lo, sizeof lo);
    std::memcpy(out + i + 4, &hi, sizeof hi);
  }
}
#endif

}  // namespace

std::vector<Isa> SupportedIsas() {
  std::vector<Isa> out = {Isa::kPortable};
#if defined(__x86_64__)
  if (__builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2")) {
    out.push_back(Isa::kAvx2);
    if (__builtin_cpu_supports("avx512f")) out.push_back(Isa::kAvx512);
  }
#endif
  return out;
}

Isa BestIsa() {
  static const Isa best = SupportedIsas().back();  // listed slowest first
  return best;
}

const char* ToString(Isa isa) {
  switch (isa) {
    case Isa::kAvx512:
      return "avx512";
    case Isa::kAvx2:
      return "avx2";
    case Isa::kPortable:
      break;
  }
  return "portable";
}

std::uint64_t GaussianWeights(const float* x, const float* y, const float* z, const Gaussian& g, float* w,
                              Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::kAvx512) return WeightsAvx512(x, y, z, g, w);
  if (isa == Isa::kAvx2) return WeightsAvx2(x, y, z, g, w);
#endif
  return WeightsPortable(x, y, z, g, w);
}

void ShadowLookups(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                   const float* nz, const ShadowEye& m, std::int32_t* pixel, float* r, float* bias, Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::kAvx512) return ShadowLookupsAvx512(x, y, z, nx, ny, nz, m, pixel, r, bias);
  if (isa == Isa::kAvx2) return ShadowLookupsAvx2(x, y, z, nx, ny, nz, m, pixel, r, bias);
#endif
  ShadowLookupsPortable(x, y, z, nx, ny, nz, m, pixel, r, bias);
}

int DiscPixels(const float* depth, int n, int i0, int i1, int j0, int j1, float u, float v, float disc2,
               float limit, std::int32_t* out, int* listed, Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::kAvx512) return DiscPixelsAvx512(depth, n, i0, i1, j0, j1, u, v, disc2, limit, out, listed);
  if (isa == Isa::kAvx2) return DiscPixelsAvx2(depth, n, i0, i1, j0, j1, u, v, disc2, limit, out, listed);
#endif
  return DiscPixelsPortable(depth, n, i0, i1, j0, j1, u, v, disc2, limit, out, listed);
}

std::uint64_t FacingMask(const float* x, const float* y, const float* z, const float* nx, const float* ny,
                         const float* nz, const ShadowEye& m, Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::kAvx512) return FacingMaskAvx512(x, y, z, nx, ny, nz, m);
  if (isa == Isa::kAvx2) return FacingMaskAvx2(x, y, z, nx, ny, nz, m);
#endif
  return FacingMaskPortable(x, y, z, nx, ny, nz, m);
}

void AddScaled(const float* w, double scale, double* out, Isa isa) {
#if defined(__x86_64__)
  if (isa == Isa::kAvx512) return AddScaledAvx512(w, scale, out);
  if (isa == Isa::kAvx2) return AddScaledAvx2(w, scale, out);
#endif
  AddScaledPortable(w, scale, out);
}

}  // namespace regard::heatmap::internal
